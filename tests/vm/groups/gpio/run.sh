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
