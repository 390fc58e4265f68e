#include "sim_worker/episode/prompt_pack.h"

#include <filesystem>
#include <functional>
#include <optional>
#include <set>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "base/file.h"
#include "base/hash.h"
#include "base/utf8.h"
#include "datasets/clgsce.h"
#include "sim_worker/episode/embedded_prompts.h"
#include "sim_worker/episode/methods.h"

namespace uavfarm::episode {
namespace {

v1::ChatMessage Message(const char* role, std::string content) {
  v1::ChatMessage m;
  m.set_role(role);
  m.set_content(std::move(content));
  return m;
}

// Reads `file` of a pack; `read` maps a file name to its text.
using FileReader = std::function<absl::StatusOr<std::string>(const std::string& file)>;

// The project layout (the default pack and "dir:PATH").
// `where` says where the layout's files are, e.g. "PATH/" or "default pack (compiled in): ".
absl::StatusOr<PromptPack> LoadProjectLayout(absl::string_view name, absl::string_view where,
                                             const FileReader& read) {
  PromptPack pack;
  pack.name = std::string(name);
  auto origin = [&where](const std::vector<std::string>& files) {
    return absl::StrCat(where, absl::StrJoin(files, " + "));
  };
  std::vector<std::string> generator;
  const std::vector<std::string> generator_files = {
      "generator_guidelines.txt", "generator_skills.txt", "generator_constraints.txt",
      "generator_examples.txt"};
  for (const std::string& f : generator_files) {
    absl::StatusOr<std::string> text = read(f);
    if (!text.ok()) return text.status();
    generator.push_back(std::string(absl::StripTrailingAsciiWhitespace(*text)));
  }
  pack.generator_prefix.push_back(Message("system", absl::StrJoin(generator, "\n\n")));
  pack.origins["generator/0"] = origin(generator_files);

  std::map<std::string, std::string> part_text;
  for (absl::string_view part : kEvaluatorParts) {
    absl::StatusOr<std::string> text = read(absl::StrCat("evaluator_", part, ".txt"));
    if (!text.ok()) return text.status();
    part_text[std::string(part)] = std::string(absl::StripTrailingAsciiWhitespace(*text));
  }
  // Every subset that contains the role.
  const std::vector<std::vector<std::string>> sets = {{"roles"},
                                                      {"roles", "rules"},
                                                      {"roles", "references"},
                                                      {"roles", "rules", "references"}};
  for (const auto& set : sets) {
    std::vector<std::string> texts, files;
    for (const std::string& p : set) {
      texts.push_back(part_text[p]);
      files.push_back(absl::StrCat("evaluator_", p, ".txt"));
    }
    pack.semantic_by_parts[PartsKey(set)] = absl::StrJoin(texts, "\n\n");
    pack.origins["semantic/" + PartsKey(set)] = origin(files);
  }
  absl::StatusOr<std::string> numerical = read("numerical_evaluator.txt");
  if (!numerical.ok()) return numerical.status();
  pack.numerical = std::string(absl::StripTrailingAsciiWhitespace(*numerical));
  pack.origins["numerical"] = origin({"numerical_evaluator.txt"});
  absl::StatusOr<std::string> message = read("evaluator_message.txt");
  if (!message.ok()) return message.status();
  pack.evaluator_message = std::string(absl::StripTrailingAsciiWhitespace(*message));
  pack.origins["evaluator_message"] = origin({"evaluator_message.txt"});
  return pack;
}

// ---- The published main.py, read as text ----
//
// Only what main.py's sentences are made of is understood: assignments and call arguments that
// concatenate string literals ('...' or "...", optionally r/u-prefixed, with Python's escapes)
// and variables with `+`, over backslash-continued or bracketed lines. Anything else is a
// change of shape and an error, never a guess.

// One term of a `+` concatenation.
struct Term {
  bool literal = false;
  std::string text;  // The literal's value, or the expression's source without whitespace.
};

bool IsIdentifierChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The length of a string-literal prefix (r, u, b, f, rb, ...) at `i` followed by a quote, or
// nullopt when no string literal starts at `i`.
std::optional<size_t> LiteralPrefixAt(absl::string_view s, size_t i) {
  size_t n = 0;
  while (n < 2 && i + n < s.size() && absl::StrContains("rRuUbBfF", s[i + n])) ++n;
  if (i + n < s.size() && (s[i + n] == '"' || s[i + n] == '\'')) {
    if (i > 0 && n > 0 && IsIdentifierChar(s[i - 1])) return std::nullopt;  // e.g. `bar"`.
    return n;
  }
  return std::nullopt;
}

// Decodes the string literal starting at `i` (its prefix included) into `value`; returns the
// index just past it. FailedPrecondition for a bytes or f-string, an unterminated literal or
// an escape uavfarm does not decode (\N{...}).
absl::StatusOr<size_t> DecodeLiteral(absl::string_view s, size_t i, std::string* value) {
  const size_t prefix = *LiteralPrefixAt(s, i);
  const std::string p = absl::AsciiStrToLower(s.substr(i, prefix));
  if (absl::StrContains(p, "b") || absl::StrContains(p, "f")) {
    return absl::FailedPreconditionError(
        absl::StrCat("a ", p, "-prefixed string, not a plain string literal"));
  }
  const bool raw = absl::StrContains(p, "r");
  i += prefix;
  const char quote = s[i];
  const bool triple = s.substr(i, 3) == std::string(3, quote);
  const size_t open = triple ? 3 : 1;
  i += open;
  while (i < s.size()) {
    const char c = s[i];
    if (c == quote && (!triple || s.substr(i, 3) == std::string(3, quote))) return i + open;
    if (c == '\n' && !triple) break;
    if (c != '\\') {
      value->push_back(c);
      ++i;
      continue;
    }
    if (i + 1 >= s.size()) break;
    const char e = s[i + 1];
    if (raw) {
      absl::StrAppend(value, s.substr(i, 2));
      i += 2;
      continue;
    }
    i += 2;
    switch (e) {
      case '\n': break;  // A continued line.
      case '\\': value->push_back('\\'); break;
      case '\'': value->push_back('\''); break;
      case '"': value->push_back('"'); break;
      case 'a': value->push_back('\a'); break;
      case 'b': value->push_back('\b'); break;
      case 'f': value->push_back('\f'); break;
      case 'n': value->push_back('\n'); break;
      case 'r': value->push_back('\r'); break;
      case 't': value->push_back('\t'); break;
      case 'v': value->push_back('\v'); break;
      case 'x': case 'u': case 'U': {
        const size_t digits = e == 'x' ? 2 : (e == 'u' ? 4 : 8);
        char32_t code = 0;
        for (size_t k = 0; k < digits; ++k) {
          const int h = i + k < s.size() ? HexValue(s[i + k]) : -1;
          if (h < 0) return absl::FailedPreconditionError(absl::StrCat("a truncated \\", std::string(1, e), " escape"));
          code = code * 16 + static_cast<char32_t>(h);
        }
        i += digits;
        base::AppendUtf8(code, value);
        break;
      }
      case 'N':
        return absl::FailedPreconditionError("a \\N{...} escape");
      default:
        if (e >= '0' && e <= '7') {
          int code = e - '0';
          for (int k = 0; k < 2 && i < s.size() && s[i] >= '0' && s[i] <= '7'; ++k, ++i) {
            code = code * 8 + (s[i] - '0');
          }
          base::AppendUtf8(static_cast<char32_t>(code), value);
        } else {
          value->push_back('\\');  // Python keeps an unknown escape as written.
          value->push_back(e);
        }
    }
  }
  return absl::FailedPreconditionError("an unterminated string literal");
}

// The source of the logical line that starts at `begin`: up to the first newline outside
// brackets and strings that is not continued by a backslash. Comments are dropped.
absl::StatusOr<std::string> LogicalLine(absl::string_view s, size_t begin) {
  std::string out;
  int depth = 0;
  size_t i = begin;
  while (i < s.size()) {
    const char c = s[i];
    if (LiteralPrefixAt(s, i)) {
      std::string ignored;
      absl::StatusOr<size_t> end = DecodeLiteral(s, i, &ignored);
      if (!end.ok()) return end.status();
      absl::StrAppend(&out, s.substr(i, *end - i));
      i = *end;
      continue;
    }
    if (c == '#') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '\\' && i + 1 < s.size() && s[i + 1] == '\n') {
      out.push_back(' ');
      i += 2;
      continue;
    }
    if (c == '\n' && depth <= 0) break;
    if (c == '(' || c == '[' || c == '{') ++depth;
    if (c == ')' || c == ']' || c == '}') --depth;
    out.push_back(c == '\n' ? ' ' : c);
    ++i;
  }
  return out;
}

// Splits `expr` at its top-level `+` into terms; adjacent literals make one literal.
absl::StatusOr<std::vector<Term>> Concatenation(absl::string_view expr) {
  std::vector<Term> terms;
  std::string source;     // The current term's source, whitespace removed.
  std::string literal;    // Its value, while it is only literals.
  bool only_literals = true, any_literal = false;
  auto finish = [&]() {
    Term t;
    t.literal = only_literals && any_literal;
    t.text = t.literal ? literal : source;
    terms.push_back(std::move(t));
    source.clear();
    literal.clear();
    only_literals = true;
    any_literal = false;
  };
  int depth = 0;
  size_t i = 0;
  while (i < expr.size()) {
    const char c = expr[i];
    if (LiteralPrefixAt(expr, i)) {
      std::string value;
      absl::StatusOr<size_t> end = DecodeLiteral(expr, i, &value);
      if (!end.ok()) return end.status();
      absl::StrAppend(&source, expr.substr(i, *end - i));
      literal += value;
      any_literal = true;
      i = *end;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (c == '+' && depth == 0) {
      finish();
      ++i;
      continue;
    }
    if (c == '(' || c == '[' || c == '{') ++depth;
    if (c == ')' || c == ']' || c == '}') --depth;
    source.push_back(c);
    only_literals = false;
    ++i;
  }
  finish();
  return terms;
}

// The placeholders a published sentence may contain, by the main.py expression they stand for.
const std::vector<std::pair<std::string, std::string>>& RunnerVariables() {
  static const auto* kVariables = new std::vector<std::pair<std::string, std::string>>{
      {"feedback.replace(\"NO\",\"\")", "{feedback}"},
      {"feedback.replace('NO','')", "{feedback}"},
      {"observation", "{observation}"},
      {"evaluator_sysprompt", "{evaluator_prompt}"},
      {"task_prompt", "{task_line}"}};
  return *kVariables;
}

// The template a concatenation makes, or FailedPrecondition naming the term that is neither a
// literal nor a known variable, or a literal that holds a placeholder of its own.
absl::StatusOr<std::string> TemplateOf(const std::vector<Term>& terms) {
  std::string out;
  for (const Term& t : terms) {
    if (t.literal) {
      for (const auto& [expr, placeholder] : RunnerVariables()) {
        if (absl::StrContains(t.text, placeholder)) {
          return absl::FailedPreconditionError(absl::StrCat(
              "a string literal holds \"", placeholder, "\", which uavfarm's templates reserve"));
        }
      }
      out += t.text;
      continue;
    }
    bool known = false;
    for (const auto& [expr, placeholder] : RunnerVariables()) {
      if (t.text == expr) {
        out += placeholder;
        known = true;
        break;
      }
    }
    if (!known) {
      return absl::FailedPreconditionError(
          absl::StrCat("it concatenates `", t.text, "`, which uavfarm cannot fill in"));
    }
  }
  return out;
}

int LineOf(absl::string_view text, size_t offset) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

// A sentence found in main.py: its template and 1-based line.
struct Found {
  std::string text;
  int line = 0;
};

// Every `NAME = <expr>` statement at the start of a line (indentation allowed), as templates.
absl::StatusOr<std::vector<Found>> Assignments(absl::string_view text, absl::string_view name,
                                               const std::string& path) {
  std::vector<Found> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == absl::string_view::npos) end = text.size();
    absl::string_view line = text.substr(start, end - start);
    const size_t indent = line.find_first_not_of(" \t");
    if (indent != absl::string_view::npos && absl::StartsWith(line.substr(indent), name)) {
      absl::string_view rest = line.substr(indent + name.size());
      const size_t eq = rest.find_first_not_of(" \t");
      if (eq != absl::string_view::npos && rest[eq] == '=' &&
          (eq + 1 >= rest.size() || rest[eq + 1] != '=')) {
        const size_t expr_at = start + indent + name.size() + eq + 1;
        const int line_no = LineOf(text, start);
        absl::StatusOr<std::string> expr = LogicalLine(text, expr_at);
        absl::StatusOr<std::vector<Term>> terms =
            expr.ok() ? Concatenation(*expr) : absl::StatusOr<std::vector<Term>>(expr.status());
        absl::StatusOr<std::string> made =
            terms.ok() ? TemplateOf(*terms) : absl::StatusOr<std::string>(terms.status());
        if (!made.ok()) {
          return absl::FailedPreconditionError(absl::StrCat(
              path, ":", line_no, ": `", name, " = ...` changed shape: ", made.status().message()));
        }
        out.push_back({*std::move(made), line_no});
      }
    }
    start = end + 1;
  }
  return out;
}

// The first arguments of every `request(...)` call outside comments, as templates (a first
// argument that is no concatenation of literals and known variables is kept as its source,
// prefixed by "`").
std::vector<Found> RequestArguments(absl::string_view text) {
  std::vector<Found> out;
  const absl::string_view call = "request(";
  for (size_t at = text.find(call); at != absl::string_view::npos;
       at = text.find(call, at + call.size())) {
    if (at > 0 && (IsIdentifierChar(text[at - 1]) || text[at - 1] == '.')) continue;
    const size_t line_start = text.rfind('\n', at) == absl::string_view::npos
                                  ? 0
                                  : text.rfind('\n', at) + 1;
    if (absl::StrContains(text.substr(line_start, at - line_start), "#")) continue;
    if (absl::StrContains(text.substr(line_start, at - line_start), "def ")) continue;
    // The first argument: up to the first top-level comma or the closing parenthesis.
    size_t i = at + call.size();
    int depth = 0;
    std::string arg;
    bool bad = false;
    while (i < text.size()) {
      if (LiteralPrefixAt(text, i)) {
        std::string ignored;
        absl::StatusOr<size_t> end = DecodeLiteral(text, i, &ignored);
        if (!end.ok()) {
          bad = true;
          break;
        }
        absl::StrAppend(&arg, text.substr(i, *end - i));
        i = *end;
        continue;
      }
      const char c = text[i];
      if (depth == 0 && (c == ',' || c == ')')) break;
      if (c == '(' || c == '[' || c == '{') ++depth;
      if (c == ')' || c == ']' || c == '}') --depth;
      arg.push_back(c);
      ++i;
    }
    if (bad) continue;
    Found f;
    f.line = LineOf(text, at);
    absl::StatusOr<std::vector<Term>> terms = Concatenation(arg);
    absl::StatusOr<std::string> made =
        terms.ok() ? TemplateOf(*terms) : absl::StatusOr<std::string>(terms.status());
    f.text = made.ok() ? *made : absl::StrCat("`", absl::StripAsciiWhitespace(arg));
    out.push_back(std::move(f));
  }
  return out;
}

// Exactly one of `found`, or FailedPrecondition saying what is missing or repeated.
absl::StatusOr<Found> TheOne(const std::vector<Found>& found, const std::string& path,
                             absl::string_view what) {
  if (found.size() == 1) return found[0];
  if (found.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat(path, ": no ", what, " found; the published main.py changed shape"));
  }
  std::vector<int> lines;
  for (const Found& f : found) lines.push_back(f.line);
  return absl::FailedPreconditionError(absl::StrCat(
      path, ": ", what, " found ", found.size(), " times (lines ", absl::StrJoin(lines, ", "),
      "), expected once; the published main.py changed shape"));
}

absl::Status NeedsPlaceholders(const Found& f, const std::string& path, absl::string_view what,
                               const std::vector<std::string>& placeholders) {
  for (const std::string& p : placeholders) {
    if (!absl::StrContains(f.text, p)) {
      return absl::FailedPreconditionError(absl::StrCat(
          path, ":", f.line, ": ", what, " no longer contains ", p,
          "; the published main.py changed shape"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<PromptPack> LoadClgsce(absl::string_view name, const std::string& dir) {
  auto read = [&](const std::string& rel) { return ReadTextFile(absl::StrCat(dir, "/", rel)); };
  PromptPack pack;
  pack.name = std::string(name);
  auto from_file = [&](const std::string& key, const std::string& rel,
                       std::string* text) -> absl::Status {
    absl::StatusOr<std::string> t = read(rel);
    if (!t.ok()) return t.status();
    *text = *std::move(t);
    pack.origins[key] = absl::StrCat(dir, "/", rel);
    return absl::OkStatus();
  };
  std::string system, api;
  if (absl::Status s = from_file("generator/0", "system_prompts/airsim_drone.txt", &system);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = from_file("generator/1", "system_prompts/airsim_drone_API.txt", &api);
      !s.ok()) {
    return s;
  }
  pack.generator_prefix.push_back(Message("system", std::move(system)));
  pack.generator_prefix.push_back(Message("user", std::move(api)));
  if (absl::Status s = from_file("semantic/own", "system_prompts/evaluator.txt",
                                 &pack.semantic_own);
      !s.ok()) {
    return s;
  }
  const std::vector<std::pair<std::vector<std::string>, const char*>> files = {
      {{"roles"}, "role.txt"},
      {{"roles", "rules"}, "role_rule.txt"},
      {{"roles", "references"}, "role_reference.txt"},
      {{"roles", "rules", "references"}, "role_rule_reference.txt"}};
  for (const auto& [parts, file] : files) {
    const std::string key = PartsKey(parts);
    if (absl::Status s = from_file("semantic/" + key,
                                   absl::StrCat("evaluator_configuration/system_prompts/", file),
                                   &pack.semantic_by_parts[key]);
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = from_file("numerical", "system_prompts/numerical_evaluator.txt",
                                 &pack.numerical);
      !s.ok()) {
    return s;
  }
  absl::StatusOr<PublishedRunnerPrompts> runner = ReadPublishedRunner(dir);
  if (!runner.ok()) return runner.status();
  // The runner sends each task line as read (readlines(): line ending and spaces kept).
  pack.task_message = "{task_line}";
  auto take = [&](const char* key, std::string text, std::string* into) {
    *into = std::move(text);
    pack.origins[key] = absl::StrCat(runner->path, ":", runner->lines[key]);
  };
  take("evaluator_message", runner->evaluator_message, &pack.evaluator_message);
  take("correction", runner->correction, &pack.correction);
  take("self_eval", runner->self_eval, &pack.self_eval);
  take("self_correction", runner->self_correction, &pack.self_correction);
  return pack;
}

}  // namespace

absl::StatusOr<PublishedRunnerPrompts> ReadPublishedRunner(const std::string& dir) {
  PublishedRunnerPrompts out;
  std::error_code ec;
  for (const std::string& candidate : {absl::StrCat(dir, "/main.py"), absl::StrCat(dir, "/code/main.py")}) {
    if (std::filesystem::is_regular_file(candidate, ec)) {
      out.path = candidate;
      break;
    }
  }
  if (out.path.empty()) {
    return absl::NotFoundError(absl::StrCat(
        "the published main.py is in neither ", dir, "/main.py nor ", dir,
        "/code/main.py; the clgsce pack reads the evaluator message, the correction prompt and "
        "Self-Refine's requests from it"));
  }
  absl::StatusOr<std::string> text = ReadTextFile(out.path);
  if (!text.ok()) return text.status();
  const std::string& path = out.path;

  absl::StatusOr<std::vector<Found>> corrections = Assignments(*text, "correction_prompt", path);
  if (!corrections.ok()) return corrections.status();
  absl::StatusOr<Found> correction =
      TheOne(*corrections, path, "correction prompt (`correction_prompt = ...`)");
  if (!correction.ok()) return correction.status();
  if (absl::Status s = NeedsPlaceholders(*correction, path, "the correction prompt",
                                         {"{feedback}"});
      !s.ok()) {
    return s;
  }

  // The two `prompt = ...` statements: the separate evaluator's message (with the task) and
  // Self-Refine's request to judge its own flight (with the evaluator prompt).
  absl::StatusOr<std::vector<Found>> prompts = Assignments(*text, "prompt", path);
  if (!prompts.ok()) return prompts.status();
  std::vector<Found> messages, self_evals;
  for (const Found& f : *prompts) {
    if (absl::StrContains(f.text, "{evaluator_prompt}")) {
      self_evals.push_back(f);
    } else if (absl::StrContains(f.text, "{task_line}")) {
      messages.push_back(f);
    }
  }
  absl::StatusOr<Found> message = TheOne(
      messages, path, "evaluator message (`prompt = ... + task_prompt + ... + observation`)");
  if (!message.ok()) return message.status();
  if (absl::Status s = NeedsPlaceholders(*message, path, "the evaluator message",
                                         {"{task_line}", "{observation}"});
      !s.ok()) {
    return s;
  }
  absl::StatusOr<Found> self_eval = TheOne(
      self_evals, path,
      "Self-Refine evaluation request (`prompt = ... + observation + ... + evaluator_sysprompt`)");
  if (!self_eval.ok()) return self_eval.status();
  if (absl::Status s = NeedsPlaceholders(*self_eval, path, "the Self-Refine evaluation request",
                                         {"{observation}"});
      !s.ok()) {
    return s;
  }

  // The generator is asked with request(...): the task line, the correction prompt, the
  // Self-Refine evaluation request, and one sentence written out, Self-Refine's regeneration.
  std::vector<Found> literal_requests;
  bool sends_task_line = false;
  for (const Found& f : RequestArguments(*text)) {
    if (f.text == "{task_line}") sends_task_line = true;
    bool placeholder = false;
    for (const auto& [expr, p] : RunnerVariables()) placeholder |= absl::StrContains(f.text, p);
    if (!f.text.empty() && f.text[0] != '`' && !placeholder) {
      literal_requests.push_back(f);
    }
  }
  if (!sends_task_line) {
    return absl::FailedPreconditionError(absl::StrCat(
        path, ": no `request(task_prompt, ...)` found (the generator's task message); the "
              "published main.py changed shape"));
  }
  absl::StatusOr<Found> self_correction = TheOne(
      literal_requests, path, "Self-Refine regeneration request (`request(\"...\", ...)`)");
  if (!self_correction.ok()) return self_correction.status();

  out.evaluator_message = message->text;
  out.correction = correction->text;
  out.self_eval = self_eval->text;
  out.self_correction = self_correction->text;
  out.lines = {{"evaluator_message", message->line},
               {"correction", correction->line},
               {"self_eval", self_eval->line},
               {"self_correction", self_correction->line}};
  return out;
}

std::string TaskLine(const v1::Task& task) {
  auto it = task.labels().find(datasets::kClgscePublishedLineLabel);
  if (it != task.labels().end()) return it->second;
  return absl::StrCat(task.text(), "\n");
}

absl::StatusOr<std::string> ReadTextFile(const std::string& path) {
  absl::StatusOr<std::string> text = base::ReadFile(path);
  if (!text.ok()) return absl::NotFoundError(absl::StrCat("cannot read ", path));
  // Python's text mode (as the published code reads its prompts) turns CRLF into LF.
  return absl::StrReplaceAll(*text, {{"\r\n", "\n"}});
}

absl::StatusOr<PromptPack> LoadPromptPack(absl::string_view spec) {
  if (spec.empty() || spec == "default") {
    return LoadProjectLayout("default", "datasets/prompts/default/ (compiled in): ",
                             [](const std::string& file) -> absl::StatusOr<std::string> {
      for (const EmbeddedPrompt& p : DefaultPackFiles()) {
        if (file == p.file) return std::string(p.text);
      }
      return absl::NotFoundError(absl::StrCat("the default prompt pack has no ", file));
    });
  }
  if (absl::StartsWith(spec, "dir:")) {
    const std::string dir(spec.substr(4));
    if (dir.empty()) return absl::InvalidArgumentError("prompt_pack: 'dir:' needs a directory");
    return LoadProjectLayout(spec, absl::StrCat(dir, "/"), [dir](const std::string& file) {
      return ReadTextFile(absl::StrCat(dir, "/", file));
    });
  }
  if (absl::StartsWith(spec, "clgsce:")) {
    const std::string dir(spec.substr(7));
    if (dir.empty()) return absl::InvalidArgumentError("prompt_pack: 'clgsce:' needs a directory");
    return LoadClgsce(spec, dir);
  }
  return absl::InvalidArgumentError(absl::StrCat(
      "prompt_pack: unknown pack '", spec, "' (expected default, dir:PATH or clgsce:DIR)"));
}

std::string PartsKey(const std::vector<std::string>& parts) {
  std::set<std::string> given(parts.begin(), parts.end());
  std::vector<std::string> ordered;
  for (absl::string_view p : kEvaluatorParts) {
    if (given.erase(std::string(p))) ordered.emplace_back(p);
  }
  for (const std::string& rest : given) ordered.push_back(rest);
  return absl::StrJoin(ordered, "+");
}

namespace {

// The key (as in PromptPack::origins) and text of the evaluator prompt for `method` under
// `config`.
absl::StatusOr<std::pair<std::string, std::string>> EvaluatorPrompt(
    const PromptPack& pack, const v1::MethodSpec& method, const v1::EvaluatorConfig& config) {
  if (!absl::StartsWith(method.observation(), "semantic/")) {
    return std::make_pair(std::string("numerical"), pack.numerical);
  }
  const bool own = config.name().empty() || config.name() == "own";
  if (own && !pack.semantic_own.empty()) {
    return std::make_pair(std::string("semantic/own"), pack.semantic_own);
  }
  std::vector<std::string> parts(config.parts().begin(), config.parts().end());
  if (parts.empty()) parts.assign(method.evaluator_parts().begin(), method.evaluator_parts().end());
  if (parts.empty()) parts = {"roles", "rules", "references"};
  const std::string key = PartsKey(parts);
  auto it = pack.semantic_by_parts.find(key);
  if (it == pack.semantic_by_parts.end()) {
    return absl::InvalidArgumentError(absl::StrCat("prompt pack ", pack.name,
                                                   " has no evaluator prompt for parts ", key));
  }
  return std::make_pair("semantic/" + key, it->second);
}

v1::PromptSource Source(std::string use, std::string origin, absl::string_view text) {
  v1::PromptSource s;
  s.set_use(std::move(use));
  s.set_origin(std::move(origin));
  s.set_fnv1a64(base::Fnv1a64Hex(text));
  return s;
}

std::string OriginIn(const PromptPack& pack, const std::string& key) {
  auto it = pack.origins.find(key);
  return it == pack.origins.end() ? absl::StrCat("prompt pack ", pack.name) : it->second;
}

// A method template resolved: the spec's text, "@PATH", or (unset) the pack's sentence `key`.
absl::StatusOr<std::pair<std::string, std::string>> MethodTemplate(
    const PromptPack& pack, const v1::MethodSpec& method, const std::string& spec_text,
    const char* field, const std::string& pack_key, const std::string& pack_text) {
  if (spec_text.empty()) {
    if (pack_text.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, ": not set, and prompt pack ", pack.name, " has no sentence for it"));
    }
    return std::make_pair(pack_text, OriginIn(pack, pack_key));
  }
  absl::StatusOr<std::string> text = ResolveTemplateText(spec_text);
  if (!text.ok()) {
    return absl::Status(text.status().code(), absl::StrCat(field, ": ", text.status().message()));
  }
  std::string origin;
  if (absl::StartsWith(spec_text, "@")) {
    origin = spec_text.substr(1);
  } else {
    absl::StatusOr<v1::MethodSpec> builtin = BuiltinMethod(method.name());
    const bool built_in =
        builtin.ok() && (spec_text == builtin->correction_template() ||
                         spec_text == builtin->self_eval_template());
    origin = built_in ? absl::StrCat("uavfarm's own wording (built-in method ", method.name(), ")")
                      : absl::StrCat("the method's ", field);
  }
  return std::make_pair(*std::move(text), std::move(origin));
}

}  // namespace

absl::StatusOr<std::string> EvaluatorSystemPrompt(const PromptPack& pack,
                                                  const v1::MethodSpec& method,
                                                  const v1::EvaluatorConfig& config) {
  absl::StatusOr<std::pair<std::string, std::string>> prompt =
      EvaluatorPrompt(pack, method, config);
  if (!prompt.ok()) return prompt.status();
  return prompt->second;
}

absl::StatusOr<EpisodePrompts> SelectEpisodePrompts(const PromptPack& pack,
                                                    const v1::MethodSpec& method,
                                                    const v1::EvaluatorConfig& config) {
  EpisodePrompts out;
  for (size_t i = 0; i < pack.generator_prefix.size(); ++i) {
    const v1::ChatMessage& m = pack.generator_prefix[i];
    out.sources.push_back(Source(
        i == 0 && m.role() == "system" ? std::string("generator system prompt")
                                       : absl::StrCat("generator message ", i + 1, " (", m.role(), ")"),
        OriginIn(pack, absl::StrCat("generator/", i)), m.content()));
  }
  if (method.evaluator() == v1::EVALUATOR_NONE) return out;

  absl::StatusOr<std::pair<std::string, std::string>> prompt =
      EvaluatorPrompt(pack, method, config);
  if (!prompt.ok()) return prompt.status();
  out.evaluator_prompt = prompt->second;
  const std::string config_name = config.name().empty() ? "own" : config.name();
  const bool self = method.evaluator() == v1::EVALUATOR_SELF;
  if (self) {
    absl::StatusOr<std::pair<std::string, std::string>> t =
        MethodTemplate(pack, method, method.self_eval_template(), "self_eval_template",
                       "self_eval", pack.self_eval);
    if (!t.ok()) return t.status();
    if (t->first.find("{observation}") == std::string::npos) {
      return absl::InvalidArgumentError("self_eval_template must contain {observation}");
    }
    out.self_eval_template = t->first;
    out.sources.push_back(Source("self-evaluation request", t->second, t->first));
    out.sources.push_back(Source(absl::StrCat("evaluator prompt (configuration ", config_name,
                                              "), in the self-evaluation request"),
                                 OriginIn(pack, prompt->first), prompt->second));
  } else {
    out.sources.push_back(Source(absl::StrCat("evaluator system prompt (configuration ",
                                              config_name, ")"),
                                 OriginIn(pack, prompt->first), prompt->second));
    out.sources.push_back(Source("evaluator message", OriginIn(pack, "evaluator_message"),
                                 pack.evaluator_message));
  }
  absl::StatusOr<std::pair<std::string, std::string>> t = MethodTemplate(
      pack, method, method.correction_template(), "correction_template",
      self ? "self_correction" : "correction", self ? pack.self_correction : pack.correction);
  if (!t.ok()) return t.status();
  if (method.evaluator() == v1::EVALUATOR_SEPARATE &&
      t->first.find("{feedback}") == std::string::npos) {
    return absl::InvalidArgumentError("correction_template must contain {feedback}");
  }
  out.correction_template = t->first;
  out.sources.push_back(
      Source(self ? "regeneration request" : "correction message", t->second, t->first));
  return out;
}

std::string FillTemplate(absl::string_view text,
                         const std::map<std::string, std::string>& values) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '{') {
      const size_t close = text.find('}', i + 1);
      if (close != absl::string_view::npos) {
        auto it = values.find(std::string(text.substr(i + 1, close - i - 1)));
        if (it != values.end()) {
          out += it->second;
          i = close + 1;
          continue;
        }
      }
    }
    out += text[i++];
  }
  return out;
}

absl::StatusOr<std::string> ResolveTemplateText(absl::string_view spec_text) {
  if (!absl::StartsWith(spec_text, "@")) return std::string(spec_text);
  const std::string path(spec_text.substr(1));
  if (path.empty()) return absl::InvalidArgumentError("template '@' needs a file path");
  absl::StatusOr<std::string> text = ReadTextFile(path);
  // Editors end a file with a newline the template's author did not mean as text.
  if (text.ok() && absl::EndsWith(*text, "\n")) text->pop_back();
  return text;
}

}  // namespace uavfarm::episode
