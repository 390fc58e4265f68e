// Prompt packs: the texts a method's generator and evaluator receive.
//
// A pack names where the prompts come from (MethodSpec.prompt_pack):
//   - "default": the project's own pack, datasets/prompts/default/, compiled in. The generator's
//     system prompt has GSCE's four parts (guidelines, skill API, constraints, examples); the
//     semantic evaluator prompt is composed from the parts of the evaluator configuration
//     (roles, rules, references, in that order); the numerical evaluator has its own prompt.
//   - "dir:PATH": a directory with the same file names as the default pack, read at run time
//     (to try edited prompts without rebuilding).
//   - "clgsce:DIR": the published CLGSCE pipeline's prompts, read at run time and used the way
//     the published main.py uses them: the generator conversation is the system message
//     system_prompts/airsim_drone.txt followed by a user message airsim_drone_API.txt, then
//     each task line as the runner read it; a semantic method's own evaluator prompt ("own",
//     main.py's) is system_prompts/evaluator.txt and the four ablation configurations are
//     evaluator_configuration/system_prompts/{role, role_rule, role_reference,
//     role_rule_reference}.txt; the numerical evaluator is
//     system_prompts/numerical_evaluator.txt. The evaluator's user message, the correction
//     prompt and Self-Refine's two requests are the string literals of the published main.py
//     (DIR/main.py, else DIR/code/main.py), parsed out of its text at load time.
// A load either returns a complete pack or an error naming the missing file (or, for main.py,
// the statement that is missing or changed shape); nothing is defaulted silently. Packs are
// immutable values; each text carries its origin, so an episode can record what it used.
#ifndef UAVFARM_SIM_WORKER_EPISODE_PROMPT_PACK_H_
#define UAVFARM_SIM_WORKER_EPISODE_PROMPT_PACK_H_

#include <map>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "uavfarm/v1/farm.pb.h"
#include "uavfarm/v1/llm.pb.h"
#include "uavfarm/v1/task.pb.h"

namespace uavfarm::episode {

struct PromptPack {
  std::string name;  // As given, e.g. "default" or "clgsce:/data/clgsce".
  // The generator's conversation before the first task message.
  std::vector<v1::ChatMessage> generator_prefix;
  // The first user message of the generator; "{task}" is replaced by the task text and
  // "{task_line}" by the task as the published runner sends it (TaskLine).
  std::string task_message = "{task}";
  // Semantic evaluator prompt per part set, keyed "roles", "roles+rules", ... (parts in the
  // order roles, rules, references).
  std::map<std::string, std::string> semantic_by_parts;
  // A semantic method's prompt under its own configuration ("own"); empty = compose its parts.
  std::string semantic_own;
  std::string numerical;  // The numerical evaluator's system prompt.
  // The evaluator's user message; "{task}" (or "{task_line}") and "{observation}" are replaced.
  std::string evaluator_message;
  // The loop's own sentences, when the pack has them (the published main.py's for
  // "clgsce:DIR"; empty for the other packs): a method whose template is unset uses these.
  std::string correction;       // To the generator after a separate evaluator's NO; {feedback}.
  std::string self_eval;        // Self-Refine's request to judge its flight; {observation}.
  std::string self_correction;  // Self-Refine's regeneration request after its own NO.
  // Where each text came from, by key: "generator/0", "generator/1", ..., "semantic/own",
  // "semantic/<parts key>", "numerical", "evaluator_message", "correction", "self_eval",
  // "self_correction".
  std::map<std::string, std::string> origins;
};

// The task as the published runner sends it: the datasets::kClgscePublishedLineLabel label
// when the task has one (datasets/clgsce.h), else its text followed by "\n". Templates name it
// "{task_line}".
std::string TaskLine(const v1::Task& task);

// The sentences the published main.py sends, parsed from its text: each is the concatenation
// of string literals and the runner's variables, turned into a template ({feedback} for
// feedback.replace("NO", ""), {observation}, {evaluator_prompt} for evaluator_sysprompt,
// {task_line} for task_prompt).
struct PublishedRunnerPrompts {
  std::string path;               // The main.py read.
  std::string evaluator_message;  // prompt = "Task description: " + task_prompt + ...
  std::string correction;         // correction_prompt = ...
  std::string self_eval;          // prompt = ... + observation + ... + evaluator_sysprompt
  std::string self_correction;    // request("...", model_name), Self-Refine's regeneration.
  std::map<std::string, int> lines;  // 1-based line of each, keyed as the fields are named.
};

// Reads DIR/main.py, else DIR/code/main.py. NotFound naming both paths when neither exists;
// FailedPrecondition naming the file and the statement when one is missing, appears more than
// once, or is not a concatenation of string literals and the known variables.
absl::StatusOr<PublishedRunnerPrompts> ReadPublishedRunner(const std::string& dir);

// Loads "default", "dir:PATH" or "clgsce:DIR". InvalidArgument for another form; NotFound
// naming the file for a missing or unreadable file.
absl::StatusOr<PromptPack> LoadPromptPack(absl::string_view spec);

// The key of a part set in semantic_by_parts: the parts in the canonical order joined by "+".
std::string PartsKey(const std::vector<std::string>& parts);

// The evaluator's system prompt for `method` under `config`: the numerical prompt when the
// method's observation is not semantic; for a semantic one the pack's own prompt when the
// configuration is the method's own ("own" or unnamed) and the pack has one, else the prompt of
// the configuration's parts (the method's parts when the configuration lists none).
// InvalidArgument when the pack has no prompt for that part set.
absl::StatusOr<std::string> EvaluatorSystemPrompt(const PromptPack& pack,
                                                  const v1::MethodSpec& method,
                                                  const v1::EvaluatorConfig& config);

// The prompts one episode of `method` (resolved) under `config` uses, selected from `pack`,
// with the method's templates resolved: inline text, "@PATH" (read now), or, when unset, the
// pack's sentence (correction, or for a self-evaluating method self_correction and
// self_eval). `sources` lists each text with its origin and hash, in the order first sent.
struct EpisodePrompts {
  std::string evaluator_prompt;     // "" for a method without an evaluator.
  std::string correction_template;  // "" for a method without an evaluator.
  std::string self_eval_template;   // Set for a self-evaluating method only.
  std::vector<v1::PromptSource> sources;
};
// InvalidArgument naming the field when a template is missing its placeholder ({feedback} for a
// separate evaluator's correction, {observation} for a self-evaluation) or unset with a pack
// that has no such sentence; NotFound for an unreadable "@PATH".
absl::StatusOr<EpisodePrompts> SelectEpisodePrompts(const PromptPack& pack,
                                                    const v1::MethodSpec& method,
                                                    const v1::EvaluatorConfig& config);

// Replaces each "{key}" of `text` by its value; other braces are left as they are.
std::string FillTemplate(absl::string_view text,
                         const std::map<std::string, std::string>& values);

// A method template as written in a MethodSpec: text, or "@PATH" to read the text from the file
// PATH at run time (wording kept outside the spec; the clgsce pack needs none: it reads the
// published sentences from main.py). One final newline of the file is dropped
// (editors add it); everything else is used byte for byte. NotFound naming the file when
// unreadable.
absl::StatusOr<std::string> ResolveTemplateText(absl::string_view spec_text);

// Reads a whole file; NotFound naming it when it cannot be read.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);

}  // namespace uavfarm::episode

#endif  // UAVFARM_SIM_WORKER_EPISODE_PROMPT_PACK_H_
