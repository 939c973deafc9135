// The GPIO trigger's configuration checks and the errors it gives without a kernel GPIO chip:
// settings a single line cannot make, line and chip specifications, and a chip that is not there
// (this machine's kernel has no GPIO chips at all; the VM tests cover real chips).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "dartcatch/drivers/trigger/gpio_config_checks.hpp"
#include "dartcatch/drivers/trigger/gpio_trigger.hpp"

namespace dt = dartcatch::trigger;

namespace {

TEST(GpioTriggerSettings, DefaultsAreAccepted) {
  EXPECT_TRUE(dt::check_gpio_settings(dt::TriggerSettings{}, "gpio gpiochip0:3").has_value());
}

TEST(GpioTriggerSettings, AnotherEnabledOutputIsAnErrorNamingIt) {
  dt::TriggerSettings s;
  s.outputs[2].enabled = true;
  const auto r = dt::check_gpio_settings(s, "gpio gpiochip0:3");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("gpio gpiochip0:3"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("output 2"), std::string::npos) << r.error().message;
}

TEST(GpioTriggerSettings, OutputZeroDisabledIsAnError) {
  dt::TriggerSettings s;
  s.outputs[0].enabled = false;
  s.outputs[1].enabled = true;
  const auto r = dt::check_gpio_settings(s, "gpio x");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("output 1"), std::string::npos) << r.error().message;
}

TEST(GpioTriggerSettings, ValidateRulesComeFirstWithTheSourceName) {
  dt::TriggerSettings s;
  s.rate_hz = 0.0;
  auto r = dt::check_gpio_settings(s, "gpio gpiochip1:trig");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("gpio gpiochip1:trig: trigger: rate"), std::string::npos) << r.error().message;
  s = {};
  s.rate_hz = 1000.0;
  s.pulse_width_ns = 1'000'000;  // a whole period
  r = dt::check_gpio_settings(s, "gpio g");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("pulse width"), std::string::npos) << r.error().message;
  s = {};
  s.outputs[0].offset_ns = 9'950'000;  // 100 Hz: offset + width past the period
  r = dt::check_gpio_settings(s, "gpio g");
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("output 0"), std::string::npos) << r.error().message;
}

TEST(GpioLineSpec, DigitsAreAnOffsetAnythingElseAName) {
  auto s = dt::parse_gpio_line_spec("12", "output_line");
  ASSERT_TRUE(s.has_value());
  EXPECT_TRUE(s->by_offset);
  EXPECT_EQ(s->offset, 12U);
  s = dt::parse_gpio_line_spec("CAM_TRIG", "output_line");
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->by_offset);
  EXPECT_EQ(s->name, "CAM_TRIG");
  s = dt::parse_gpio_line_spec("12a", "output_line");
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->by_offset);
}

TEST(GpioLineSpec, EmptyOrHugeIsAnErrorNamingTheField) {
  auto s = dt::parse_gpio_line_spec("", "input_line");
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("input_line"), std::string::npos) << s.error().message;
  s = dt::parse_gpio_line_spec("99999999999999", "output_line");
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message.find("output_line"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("out of range"), std::string::npos) << s.error().message;
}

TEST(GpioChipSpec, PathNameNumberOrLabel) {
  EXPECT_EQ(dt::parse_gpio_chip_spec("/dev/gpiochip3")->path, "/dev/gpiochip3");
  EXPECT_EQ(dt::parse_gpio_chip_spec("gpiochip3")->path, "/dev/gpiochip3");
  EXPECT_EQ(dt::parse_gpio_chip_spec("3")->path, "/dev/gpiochip3");
  const auto label = dt::parse_gpio_chip_spec("gpio-sim.0-node0");
  EXPECT_EQ(label->path, "");
  EXPECT_EQ(label->label, "gpio-sim.0-node0");
  EXPECT_EQ(dt::parse_gpio_chip_spec("gpiochipX")->label, "gpiochipX");
  EXPECT_FALSE(dt::parse_gpio_chip_spec("").has_value());
}

bool host_has_gpio_chips() {
  const auto chips = dt::list_gpio_chips();
  return !chips.has_value() || !chips->empty();
}

TEST(GpioTriggerOpen, MissingChipByNameIsAnErrorNamingIt) {
  dt::GpioTriggerConfig c;
  c.chip = "gpiochip987";
  c.output_line = "0";
  const auto r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("gpiochip987"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("does not exist"), std::string::npos) << r.error().message;
  if (!host_has_gpio_chips()) {
    EXPECT_NE(r.error().message.find("this host has no GPIO chips"), std::string::npos) << r.error().message;
  }
}

TEST(GpioTriggerOpen, MissingChipByLabelIsAnErrorNamingIt) {
  dt::GpioTriggerConfig c;
  c.chip = "no-such-trigger-chip";
  c.output_line = "trig";
  const auto r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("'no-such-trigger-chip'"), std::string::npos) << r.error().message;
}

TEST(GpioTriggerOpen, PathThatIsNoGpioChipIsAnError) {
  dt::GpioTriggerConfig c;
  c.chip = "/dev/null";
  c.output_line = "0";
  const auto r = dt::open_gpio_trigger(c);
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().message.find("/dev/null"), std::string::npos) << r.error().message;
}

TEST(GpioTriggerList, ListsWhatTheHostHas) {
  const auto chips = dt::list_gpio_chips();
  ASSERT_TRUE(chips.has_value()) << chips.error().message;
  std::size_t dev_chips = 0;
  for (const auto& e : std::filesystem::directory_iterator("/dev"))
    if (e.path().filename().string().rfind("gpiochip", 0) == 0) ++dev_chips;
  EXPECT_EQ(chips->size(), dev_chips);
}

}  // namespace
