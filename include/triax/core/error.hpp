// What a failed library call says, in the library's own words and in parts a front end can
// put in its own: the command line names its flags ("--model planar"), Python its keywords,
// while the library names the option it has (MagCalibratorOptions::model = planar).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace triax {

enum class ErrorCode {
  failed,          // the call could not do what was asked; the message says why
  invalid_option,  // an option out of its range: field, value and limit say which
  bad_input,       // the input is malformed or lacks what the call needs
  not_determined,  // the data do not determine the fit (too few poses, one turn axis, no motion)
};

// A place in the message where it names an option the caller sets: `text` is how the message
// says it, `option` the library's name ("MagCalibratorOptions::model"), `value` the value it
// names or asks for ("planar", or "HZ" for "give a rate"). A front end replaces `text` by
// its own words for (option, value).
struct OptionMention {
  std::string option;
  std::string value;
  std::string text;
};

struct Error {
  std::string message;
  ErrorCode code = ErrorCode::failed;
  // For invalid_option: which option, what it was, what it must be ("> 0").
  std::string field{};
  std::string value{};
  std::string limit{};
  std::vector<OptionMention> mentions{};

  // The same error, its message led by `prefix` ("path: "); the mentions stay valid.
  Error prefixed(std::string_view prefix) const;
};

// An option named in a message: the text "option = value" ("option" when the value is empty),
// recorded so that a front end can name it its own way.
OptionMention mention(std::string option, std::string value = {});
// The same, said in the message as `text` (where the option is one part of what to do).
OptionMention mention(std::string option, std::string value, std::string text);
// An option the caller is asked to give: the text names the option alone, `placeholder` says
// what to give ("HZ", "SECONDS") for a front end that writes it.
OptionMention ask_for(std::string option, std::string placeholder);

// Builds a message from text and mentions: Message{} << "drop " << mention("x") << " and ...".
class Message {
 public:
  Message& operator<<(std::string_view text);
  Message& operator<<(OptionMention mention);
  Error error(ErrorCode code = ErrorCode::failed) const;

 private:
  Error error_;
};

// An option out of range: "StaticOptions::min_static_s = 0: expected > 0", with code, field,
// value and limit set. `unit` follows the value ("0 s"); `limit` is what it must be.
Error invalid_option(std::string field, std::string value, std::string limit, std::string_view unit = {});
// An option refused for a reason that is not a range: "ExportOptions::instance = 3: ArduPilot
// has sensor slots 0, 1 and 2", with code, field, value and limit (the reason) set. An empty
// value names the option alone (no one part of it is at fault).
Error refused_option(std::string field, std::string value, std::string reason);

// `message` with each mention's text replaced by words(mention): how a front end says an error
// its own way. The mentions are found in order, each after the one before; one whose text is
// not there (a message rewritten without it) is left out, and so is one whose words are empty.
std::string reworded(const Error& error, const std::function<std::string(const OptionMention&)>& words);

}  // namespace triax
