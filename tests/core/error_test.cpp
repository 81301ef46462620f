#include "triax/core/error.hpp"

#include <gtest/gtest.h>

namespace triax {
namespace {

// A front end's words for the two options below.
std::string flag_of(const OptionMention& m) {
  if (m.option == "LoadOptions::rate_hz") return m.value.empty() ? "--rate" : "--rate " + m.value;
  if (m.option == "MagCalibratorOptions::model") return "--model " + m.value;
  return {};
}

TEST(Error, AMessageRecordsTheOptionsItNames) {
  const Error e = (Message{} << "no sample rate: give " << ask_for("LoadOptions::rate_hz", "HZ") << ", or use "
                             << mention("MagCalibratorOptions::model", "hard"))
                      .error(ErrorCode::not_determined);
  EXPECT_EQ(e.message, "no sample rate: give LoadOptions::rate_hz, or use MagCalibratorOptions::model = hard");
  EXPECT_EQ(e.code, ErrorCode::not_determined);
  ASSERT_EQ(e.mentions.size(), 2u);
  EXPECT_EQ(e.mentions[0].option, "LoadOptions::rate_hz");
  EXPECT_EQ(e.mentions[0].value, "HZ");
  EXPECT_EQ(e.mentions[1].text, "MagCalibratorOptions::model = hard");
  EXPECT_EQ(reworded(e, flag_of), "no sample rate: give --rate HZ, or use --model hard");
}

TEST(Error, AnInvalidOptionSaysFieldValueAndLimit) {
  const Error e = invalid_option("StaticOptions::min_static_s", "0", "> 0", "s");
  EXPECT_EQ(e.message, "StaticOptions::min_static_s = 0 s: expected > 0");
  EXPECT_EQ(e.code, ErrorCode::invalid_option);
  EXPECT_EQ(e.field, "StaticOptions::min_static_s");
  EXPECT_EQ(e.value, "0");
  EXPECT_EQ(e.limit, "> 0");
  const auto words = [](const OptionMention& m) { return "--min-static " + m.value; };
  EXPECT_EQ(reworded(e, words), "--min-static 0 s: expected > 0");
}

TEST(Error, ARefusedOptionSaysFieldValueAndReason) {
  const Error e = refused_option("ExportOptions::instance", "3", "ArduPilot has sensor slots 0, 1 and 2");
  EXPECT_EQ(e.message, "ExportOptions::instance = 3: ArduPilot has sensor slots 0, 1 and 2");
  EXPECT_EQ(e.code, ErrorCode::invalid_option);
  EXPECT_EQ(e.field, "ExportOptions::instance");
  EXPECT_EQ(e.value, "3");
  EXPECT_EQ(e.limit, "ArduPilot has sensor slots 0, 1 and 2");
  // No one value at fault: the option alone.
  EXPECT_EQ(refused_option("LoadOptions::columns", "", "give all three of ax, ay, az").message,
            "LoadOptions::columns: give all three of ax, ay, az");
}

TEST(Error, APrefixKeepsTheMentions) {
  const Error head = (Message{} << "use " << mention("MagCalibratorOptions::model", "hard")).error();
  const Error e = head.prefixed("rec.csv: ");
  EXPECT_EQ(e.message, "rec.csv: use MagCalibratorOptions::model = hard");
  EXPECT_EQ(reworded(e, flag_of), "rec.csv: use --model hard");
}

TEST(Error, MentionsAreFoundInOrderAndOnlyOnce) {
  // The same text twice, for two mentions: each replaces its own place.
  const Error e =
      (Message{} << "no " << mention("LoadOptions::rate_hz") << ": give " << ask_for("LoadOptions::rate_hz", "HZ"))
          .error();
  EXPECT_EQ(e.message, "no LoadOptions::rate_hz: give LoadOptions::rate_hz");
  EXPECT_EQ(reworded(e, flag_of), "no --rate: give --rate HZ");
  // A mention the front end has no words for keeps the library's; a message rewritten
  // without the mention's text is left as it is.
  Error rewritten = e;
  rewritten.message = "something else";
  EXPECT_EQ(reworded(rewritten, flag_of), "something else");
  const auto none = [](const OptionMention&) { return std::string(); };
  EXPECT_EQ(reworded(e, none), e.message);
}

}  // namespace
}  // namespace triax
