#!/bin/sh
# xvfb_run.sh: run a GLFW test program on the X display it is given, or on a
# private Xvfb server (xvfb-run -a picks a free display number) when DISPLAY
# is unset. Exit 77 (ctest: skipped) when neither a display nor xvfb-run exists.
#   usage: xvfb_run.sh program [args...]
if [ -n "${DISPLAY:-}" ]; then
  exec "$@"
fi
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "xvfb_run.sh: DISPLAY unset and xvfb-run not found: skipped"
  exit 77
fi
exec xvfb-run -a -s "-screen 0 640x480x24" "$@"
