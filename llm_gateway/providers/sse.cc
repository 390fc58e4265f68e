#include "llm_gateway/providers/sse.h"

#include <utility>

#include "absl/strings/match.h"

namespace uavfarm::gateway {
namespace {

using nlohmann::json;

int64_t IntOf(const json& object, const char* name) {
  if (!object.is_object() || !object.contains(name)) return 0;
  const json& v = object[name];
  return v.is_number_integer() ? v.get<int64_t>() : 0;
}

// Appends `piece` to the string member `name` of `object` (created when absent).
void AppendString(json& object, const char* name, const json& piece) {
  if (!piece.is_string()) return;
  if (!object.contains(name) || !object[name].is_string()) object[name] = "";
  object[name] = object[name].get<std::string>() + piece.get<std::string>();
}

}  // namespace

bool SseParser::Feed(absl::string_view bytes,
                     const std::function<bool(const SseEvent&)>& on_event) {
  for (char c : bytes) {
    if (skip_lf_) {
      skip_lf_ = false;
      if (c == '\n') continue;  // The LF of a CRLF whose CR ended the line.
    }
    if (c == '\r' || c == '\n') {
      skip_lf_ = c == '\r';
      if (!EndLine(on_event)) return false;
      continue;
    }
    line_.push_back(c);
  }
  return true;
}

bool SseParser::EndLine(const std::function<bool(const SseEvent&)>& on_event) {
  // Swapped, not moved: GCC 12 at -O3 takes a moved-from short string's buffer for unset
  // (-Wmaybe-uninitialized).
  std::string line;
  line.swap(line_);
  if (line.empty()) {
    // A blank line dispatches the event read so far.
    if (!has_data_) {
      event_ = SseEvent();
      return true;
    }
    SseEvent event = std::move(event_);
    event_ = SseEvent();
    has_data_ = false;
    return on_event(event);
  }
  if (line[0] == ':') return true;  // A comment: servers send them to keep the connection up.
  absl::string_view field = line;
  absl::string_view value;
  const size_t colon = field.find(':');
  if (colon != absl::string_view::npos) {
    value = field.substr(colon + 1);
    field = field.substr(0, colon);
    if (absl::StartsWith(value, " ")) value.remove_prefix(1);
  }
  if (field == "data") {
    if (has_data_) event_.data.push_back('\n');
    event_.data.append(value.data(), value.size());
    has_data_ = true;
  } else if (field == "event") {
    event_.event = std::string(value);
  }
  // "id", "retry" and unknown fields do not matter for a completion.
  return true;
}

absl::Status ChatChunkAccumulator::Add(const json& chunk) {
  if (!chunk.is_object() || !chunk.contains("choices") || !chunk["choices"].is_array()) {
    return absl::DataLossError("stream chunk has no choices array");
  }
  if (chunk.contains("model") && chunk["model"].is_string() && model_.empty()) {
    model_ = chunk["model"].get<std::string>();
  }
  for (const auto& [name, value] : chunk.items()) {
    // The envelope is the gateway's to write; "obfuscation" pads each chunk, not the reply.
    if (name == "id" || name == "object" || name == "created" || name == "model" ||
        name == "choices" || name == "usage" || name == "obfuscation" || value.is_null()) {
      continue;
    }
    fields_[name] = value;
  }
  if (chunk.contains("usage") && chunk["usage"].is_object()) usage_ = chunk["usage"];
  for (const json& c : chunk["choices"]) {
    if (!c.is_object()) return absl::DataLossError("stream chunk has a choice that is not an object");
    const int64_t index = c.contains("index") && c["index"].is_number_integer()
                              ? c["index"].get<int64_t>()
                              : 0;
    Choice& choice = choices_[index];
    bool delta_seen = false;
    if (c.contains("delta") && c["delta"].is_object()) {
      const json& delta = c["delta"];
      if (delta.contains("role") && delta["role"].is_string()) {
        choice.role = delta["role"].get<std::string>();
      }
      if (delta.contains("content") && delta["content"].is_string()) {
        choice.content += delta["content"].get<std::string>();
        choice.has_content = true;
        delta_seen = true;
      }
      if (delta.contains("refusal") && delta["refusal"].is_string()) {
        choice.refusal += delta["refusal"].get<std::string>();
        choice.has_refusal = true;
        delta_seen = true;
      }
      if (delta.contains("tool_calls") && delta["tool_calls"].is_array()) {
        for (const json& t : delta["tool_calls"]) {
          if (!t.is_object()) continue;
          const int64_t tool_index = IntOf(t, "index");
          json& call = choice.tool_calls[tool_index];
          if (call.is_null()) call = json::object();
          for (const char* name : {"id", "type"}) {
            if (t.contains(name) && t[name].is_string() && !call.contains(name)) call[name] = t[name];
          }
          if (t.contains("function") && t["function"].is_object()) {
            if (!call.contains("function")) call["function"] = json::object();
            AppendString(call["function"], "name", t["function"].value("name", json()));
            AppendString(call["function"], "arguments", t["function"].value("arguments", json()));
          }
          delta_seen = true;
        }
      }
    }
    if (c.contains("logprobs") && c["logprobs"].is_object()) {
      if (choice.logprobs.is_null()) choice.logprobs = json::object();
      for (const auto& [name, part] : c["logprobs"].items()) {
        if (!part.is_array()) continue;
        json& all = choice.logprobs[name];
        if (!all.is_array()) all = json::array();
        for (const json& entry : part) all.push_back(entry);
      }
    }
    if (c.contains("finish_reason") && c["finish_reason"].is_string()) {
      choice.finish_reason = c["finish_reason"];
    }
    if (delta_seen) ++delta_chunks_;
  }
  return absl::OkStatus();
}

bool ChatChunkAccumulator::finished() const {
  for (const auto& [index, choice] : choices_) {
    if (choice.finish_reason.is_string()) return true;
  }
  return false;
}

absl::StatusOr<ProviderReply> ChatChunkAccumulator::Reply() const {
  if (choices_.empty()) return absl::DataLossError("the stream carried no choice");
  const Choice& first = choices_.begin()->second;
  ProviderReply reply;
  reply.content = first.content;
  reply.model = model_;
  if (first.finish_reason.is_string()) reply.finish_reason = first.finish_reason.get<std::string>();
  if (usage_.is_object()) {
    reply.prompt_tokens = IntOf(usage_, "prompt_tokens");
    reply.completion_tokens = IntOf(usage_, "completion_tokens");
    if (usage_.contains("completion_tokens_details")) {
      reply.reasoning_tokens = IntOf(usage_["completion_tokens_details"], "reasoning_tokens");
    }
  }
  return reply;
}

json ChatChunkAccumulator::ProviderJson() const {
  json choices = json::array();
  for (const auto& [index, choice] : choices_) {
    json message = {{"role", choice.role}};
    message["content"] =
        choice.has_content || choice.tool_calls.empty() ? json(choice.content) : json(nullptr);
    if (choice.has_refusal) message["refusal"] = choice.refusal;
    if (!choice.tool_calls.empty()) {
      json calls = json::array();
      for (const auto& [tool_index, call] : choice.tool_calls) calls.push_back(call);
      message["tool_calls"] = std::move(calls);
    }
    choices.push_back({{"index", index},
                       {"message", std::move(message)},
                       {"logprobs", choice.logprobs},
                       {"finish_reason", choice.finish_reason}});
  }
  json out = fields_;
  out["choices"] = std::move(choices);
  if (usage_.is_object()) out["usage"] = usage_;
  return out;
}

}  // namespace uavfarm::gateway
