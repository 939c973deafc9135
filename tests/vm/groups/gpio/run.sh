#!/bin/sh
# The gpio group, inside the VM: the GPIO trigger source's tests (vm_gpio_test, GoogleTest) on
# gpio-sim chips that each test makes through configfs and removes again.
# Prints one "DCVM RESULT <name> PASS|FAIL" line per test for init and the host script.
result() { echo "DCVM RESULT $1 $2"; }
mkdir -p /sys/kernel/config
mount -t configfs configfs /sys/kernel/config 2>/dev/null || grep -q ' /sys/kernel/config ' /proc/mounts || {
  result VmGpio.configfs FAIL
  exit 0
}
[ -d /sys/kernel/config/gpio-sim ] || { result VmGpio.gpio-sim-loaded FAIL; exit 0; }

# timeout: a hung test fails here instead of running into the host's VM time-out.
{ timeout 120 vm_gpio_test --gtest_filter="$DCVM_FILTER" 2>&1; echo "$?" > /tmp/gtest.rc; } | tee /tmp/gtest.log
sed -n 's/^\[       OK \] \([A-Za-z0-9_./]*\) .*/DCVM RESULT \1 PASS/p
        s/^\[  FAILED  \] \([A-Za-z0-9_./]*\) (.*/DCVM RESULT \1 FAIL/p' /tmp/gtest.log
if [ "$(cat /tmp/gtest.rc)" != 0 ] && ! grep -q '^\[  FAILED  \]' /tmp/gtest.log; then
  result vm_gpio_test.exit-$(cat /tmp/gtest.rc) FAIL  # crashed before reporting
fi
# The chips are gone again (each test removes its own): what is left shows here.
echo "gpio chips left after the tests:"
/usr/bin/gpioinfo 2>&1 | head -n 20

# 2. `dartcatch trigger` as a user runs it on a GPIO line (README, docs/trigger.md): a gpio-sim
# chip with a named line, listed, then 100 pulses at 100 Hz monitored into a trigger log.
case "$DCVM_FILTER" in
  '*'|*Monitor*) ;;
  *) exit 0 ;;
esac
cfg=/sys/kernel/config/gpio-sim/dc-cli
mkdir -p "$cfg/bank0/line0" && echo 4 > "$cfg/bank0/num_lines" && echo trig > "$cfg/bank0/line0/name" &&
  echo 1 > "$cfg/live" || { result VmGpioMonitor.chip FAIL; exit 0; }
chip="$(cat "$cfg/bank0/chip_name")"
dartcatch trigger list > /tmp/trigger-list.log 2>&1
echo "--- dartcatch trigger list ---"
cat /tmp/trigger-list.log
timeout 60 dartcatch trigger monitor --source gpio --chip "$chip" --output-line trig --rate 100 --count 100 \
  --log /tmp/gpio-triggers.csv > /tmp/monitor.log 2>&1
monitor_rc=$?
echo "--- dartcatch trigger monitor --source gpio ---"
cat /tmp/monitor.log
rows=$(($(wc -l < /tmp/gpio-triggers.csv) - 1))
# The whole log, for tests/data/trigger_logs (docs/trigger.md, "Trigger log").
echo "DCVM FILE gpio-monitor-100hz.csv BEGIN"; cat /tmp/gpio-triggers.csv; echo "DCVM FILE END"
echo 0 > "$cfg/live"
rmdir "$cfg/bank0/line0" "$cfg/bank0" "$cfg"
grep -q "gpio   /dev/$chip $chip" /tmp/trigger-list.log && grep -q "line 0 'trig' output\|line 0 'trig' input" /tmp/trigger-list.log &&
  result VmGpioMonitor.ListShowsTheChipAndItsLines PASS || result VmGpioMonitor.ListShowsTheChipAndItsLines FAIL
# Pulses the emulated machine made late are counted as gaps; every slot is an event or a gap.
events=$(sed -n 's/^trigger gpio .*: \([0-9]*\) events in .* 0 out of order$/\1/p' /tmp/monitor.log)
gaps=$(sed -n 's/^stopped | events [0-9]* | gaps \([0-9]*\) .*/\1/p' /tmp/monitor.log)
echo "monitor: $events events, $gaps gaps, trigger log $rows rows"
if [ "$monitor_rc" = 0 ] && [ -n "$events" ] && [ "$events" = "$rows" ] && [ "$((events + gaps))" -ge 100 ] &&
   grep -q ',gpio,scheduled$' /tmp/gpio-triggers.csv; then
  result VmGpioMonitor.MonitorsAHundredPulses PASS
else
  result VmGpioMonitor.MonitorsAHundredPulses FAIL
fi
