#!/usr/bin/env python3
"""Old against new: compares run files (torsim-run/1) variable by variable.

    compare_runs.py OLD.h5 NEW.h5 [OLD2.h5 NEW2.h5 ...]
    compare_runs.py --dirs OLD_DIR NEW_DIR     (every *.h5 present in both)

For each pair: the status and sample count of each, how many datasets are
bit-identical, and for those that differ the largest difference relative to
the variable's range, and the largest relative difference of the final
state (q, object_position). Exit 0 when every pair is bit-identical, 1 when
something differs, 2 on bad usage."""
import pathlib
import sys

import h5py
import numpy as np

# Attributes that record the machine and the moment, not the result.
VOLATILE = {"wall_time", "git_commit", "source", "history", "date_created", "torsim_version",
            "plugins", "steps_per_second", "timings"}


def datasets(f):
    out = {}
    f.visititems(lambda n, o: out.__setitem__(n, o) if isinstance(o, h5py.Dataset) else None)
    return out


def attr(f, k):
    v = f.attrs.get(k)
    return v.decode() if isinstance(v, bytes) else v


def compare(old, new):
    with h5py.File(old, "r") as a, h5py.File(new, "r") as b:
        da, db = datasets(a), datasets(b)
        same, differ, notes = 0, [], []
        for name in sorted(set(da) | set(db)):
            if name not in da or name not in db:
                notes.append(f"{name} only in {'new' if name in db else 'old'}")
                continue
            x, y = da[name][()], db[name][()]
            if x.shape != y.shape:
                differ.append((name, float("inf"), "shape " + str(x.shape) + " -> " + str(y.shape)))
                continue
            if x.tobytes() == y.tobytes():
                same += 1
                continue
            if x.dtype.kind in "fc":
                fx, fy = x.astype(float), y.astype(float)
                rng = np.nanmax(fx) - np.nanmin(fx) if np.isfinite(fx).any() else 1.0
                d = np.nanmax(np.abs(fx - fy)) / (rng if rng > 0 else 1.0)
                differ.append((name, float(d), ""))
            else:
                differ.append((name, float("nan"), "non-float"))
        final = {}
        for v in ("q", "object_position"):
            if v in da and v in db:
                x, y = da[v][()][-1], db[v][()][-1]
                final[v] = float(np.max(np.abs(x - y) / np.maximum(np.abs(x), 1e-300)))
        sa = (attr(a, "status"), da["time"].shape[0] if "time" in da else 0)
        sb = (attr(b, "status"), db["time"].shape[0] if "time" in db else 0)
        attrs_differ = [k for k in sorted(set(a.attrs) | set(b.attrs))
                        if k not in VOLATILE and str(a.attrs.get(k)) != str(b.attrs.get(k))]
    print(f"{pathlib.Path(new).name}: status {sa[0]}/{sb[0]}, samples {sa[1]}/{sb[1]}, "
          f"{same} datasets bit-identical, {len(differ)} differ")
    for name, d, why in sorted(differ, key=lambda t: -t[1] if t[1] == t[1] else 0):
        print(f"    {name}: {why or f'max |Δ| / range = {d:.3g}'}")
    for v, d in final.items():
        if d > 0:
            print(f"    final {v}: max relative difference {d:.3g}")
    for n in notes:
        print("    " + n)
    if attrs_differ:
        print("    attributes that differ: " + ", ".join(attrs_differ))
    return not differ and not notes and sa == sb and not attrs_differ


def main(argv):
    if len(argv) == 3 and argv[0] == "--dirs":
        old, new = pathlib.Path(argv[1]), pathlib.Path(argv[2])
        pairs = [(old / p.name, p) for p in sorted(new.glob("*.h5")) if (old / p.name).exists()]
    elif argv and len(argv) % 2 == 0:
        pairs = list(zip(argv[0::2], argv[1::2]))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    ok = all([compare(a, b) for a, b in pairs])
    print("all bit-identical" if ok else "results differ")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
