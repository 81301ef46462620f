#include "triax/core/error.hpp"

#include <utility>

namespace triax {

Error Error::prefixed(std::string_view prefix) const {
  Error out = *this;
  out.message.insert(0, prefix);
  return out;
}

OptionMention mention(std::string option, std::string value) {
  std::string text = value.empty() ? option : option + " = " + value;
  return {std::move(option), std::move(value), std::move(text)};
}

OptionMention mention(std::string option, std::string value, std::string text) {
  return {std::move(option), std::move(value), std::move(text)};
}

OptionMention ask_for(std::string option, std::string placeholder) {
  std::string text = option;
  return {std::move(option), std::move(placeholder), std::move(text)};
}

Message& Message::operator<<(std::string_view text) {
  error_.message += text;
  return *this;
}

Message& Message::operator<<(OptionMention mention) {
  error_.message += mention.text;
  error_.mentions.push_back(std::move(mention));
  return *this;
}

Error Message::error(ErrorCode code) const {
  Error out = error_;
  out.code = code;
  return out;
}

Error invalid_option(std::string field, std::string value, std::string limit, std::string_view unit) {
  Message m;
  m << mention(field, value);
  if (!unit.empty()) m << " " << unit;
  m << ": expected " << limit;
  Error out = m.error(ErrorCode::invalid_option);
  out.field = std::move(field);
  out.value = std::move(value);
  out.limit = std::move(limit);
  return out;
}

Error refused_option(std::string field, std::string value, std::string reason) {
  Error out = (Message{} << mention(field, value) << ": " << reason).error(ErrorCode::invalid_option);
  out.field = std::move(field);
  out.value = std::move(value);
  out.limit = std::move(reason);
  return out;
}

std::string reworded(const Error& error, const std::function<std::string(const OptionMention&)>& words) {
  std::string out = error.message;
  std::size_t from = 0;
  for (const OptionMention& m : error.mentions) {
    const std::size_t at = out.find(m.text, from);
    if (at == std::string::npos) continue;
    const std::string said = words(m);
    if (said.empty()) {
      from = at + m.text.size();
      continue;
    }
    out.replace(at, m.text.size(), said);
    from = at + said.size();
  }
  return out;
}

}  // namespace triax
