#!/usr/bin/env bash
# The name issue 11 gives the firmware check: the same as scripts/qemu/run-firmware.sh.
exec bash "$(dirname "$0")/qemu/run-firmware.sh" "$@"
