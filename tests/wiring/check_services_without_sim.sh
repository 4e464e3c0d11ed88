#!/bin/sh
# The flight path holds no simulator: no services library (nor anything it loads) needs
# libcoopnav_sim. Arguments: the services libraries' files. Fails naming the library that does.
set -eu
status=0
for lib in "$@"; do
  if [ ! -f "$lib" ]; then
    echo "missing library: $lib"
    status=1
    continue
  fi
  needed=$(LD_LIBRARY_PATH="$(dirname "$lib")" ldd "$lib" | awk '{print $1}')
  if echo "$needed" | grep -q 'libcoopnav_sim\.so'; then
    echo "$(basename "$lib") links libcoopnav_sim:"
    echo "$needed" | grep coopnav | sed 's/^/  /'
    status=1
  else
    echo "ok: $(basename "$lib") ($(echo "$needed" | grep -c coopnav) coopnav libraries, no libcoopnav_sim)"
  fi
done
exit $status
