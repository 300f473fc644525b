#!/usr/bin/env bash
# What `torsim --help` and `torsim plugins` load: torsim::core and the
# executable do not need HDF5, so neither command maps libhdf5 (nor the
# libcurl/TLS/Kerberos chain under it, the bulk of a process's start-up page
# faults); `torsim run` loads it with the commands module (on a
# second thread, while the run computes) and writes a file that opens; with
# the module missing, `torsim run` says so, exits 1 and leaves no file.
#   startup_libraries_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$(realpath "$1") work=$2/startup_libraries
rm -rf "$work" && mkdir -p "$work"
torsim=$build/bin/torsim
status=0
for lib in "$torsim" "$build"/lib*/libtorsim_core.so; do
  if readelf -d "$lib" | grep -E 'NEEDED.*(hdf5|curl)'; then
    echo "FAIL: $lib needs HDF5"; status=1
  fi
done
loaded() {  # the libraries a command maps, by the loader's own account
  LD_DEBUG=files "$torsim" "$@" 2>&1 >/dev/null | sed -n 's/.*file=\([^ ]*\) \[0\];  needed by.*/\1/p;s/.*file=\([^ ]*\) \[0\];  dynamically loaded by.*/\1/p' | sort -u
}
for cmd in --help plugins; do
  libs=$(loaded $cmd)
  [ -n "$libs" ] || { echo "FAIL: LD_DEBUG=files showed nothing for torsim $cmd"; status=1; }
  if grep -E 'hdf5|curl' <<< "$libs"; then
    echo "FAIL: torsim $cmd loads HDF5"; status=1
  else
    echo "torsim $cmd: $(wc -l <<< "$libs") libraries, no HDF5"
  fi
done
libs=$(LD_DEBUG=files "$torsim" run "$3" -q -o "$work/run.h5" --set t_end=0.05 2>&1 >/dev/null | grep -c 'libhdf5_serial.so' || true)
[ "$libs" -gt 0 ] || { echo "FAIL: torsim run did not load HDF5 (LD_DEBUG)"; status=1; }
/usr/bin/python3 -c "import h5py, sys; f = h5py.File(sys.argv[1]); assert f['time'].shape[0] == 51, f['time'].shape" "$work/run.h5" \
  || { echo "FAIL: torsim run's file"; status=1; }
# the executable and its libraries without libtorsim_commands.so
mkdir -p "$work/nomodule/bin" "$work/nomodule/lib"
cp "$torsim" "$work/nomodule/bin/"
for f in "$build"/lib/libtorsim_core.so* "$build"/lib/libtorsim_sdk.so* "$build"/lib/torsim; do
  ln -s "$f" "$work/nomodule/lib/"
done
set +e
msg=$("$work/nomodule/bin/torsim" run "$3" -q -o "$work/nomodule/run.h5" --set t_end=0.05 2>&1)
rc=$?
set -e
if [ $rc -ne 1 ] || ! grep -q "cannot load its commands module" <<< "$msg"; then
  echo "FAIL: torsim run without its module: exit $rc: $msg"; status=1
elif [ -e "$work/nomodule/run.h5" ] || [ -e "$work/nomodule/run.h5.tmp" ]; then
  echo "FAIL: torsim run without its module left a file: $(ls "$work/nomodule")"; status=1
else
  echo "torsim run without its module: exit 1, \"$msg\", no file left"
fi
exit $status
