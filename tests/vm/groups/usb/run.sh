#!/bin/sh
# The usb group, inside the VM: the USB trigger controller's libusb driver against the
# FunctionFS emulator on dummy_hcd (vm_usb_test, GoogleTest; each test starts its own emulator).
# Prints one "DCVM RESULT <name> PASS|FAIL" line per test for init and the host script.
result() { echo "DCVM RESULT $1 $2"; }
mountpoint -q /sys/kernel/config || mount -t configfs none /sys/kernel/config
echo "UDCs: $(ls /sys/class/udc)"
{ timeout 240 vm_usb_test --gtest_filter="$DCVM_FILTER" 2>&1; echo "$?" > /tmp/gtest.rc; } | tee /tmp/gtest.log
sed -n 's/^\[       OK \] \([A-Za-z0-9_./]*\) .*/DCVM RESULT \1 PASS/p
        s/^\[  FAILED  \] \([A-Za-z0-9_./]*\) (.*/DCVM RESULT \1 FAIL/p' /tmp/gtest.log
if [ "$(cat /tmp/gtest.rc)" != 0 ] && ! grep -q '^\[  FAILED  \]' /tmp/gtest.log; then
  result vm_usb_test.exit-$(cat /tmp/gtest.rc) FAIL  # crashed before reporting
fi
