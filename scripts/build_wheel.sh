#!/usr/bin/env bash
# Builds the portable wheel of the Python package: one wheel that runs on any x86-64 Linux
# machine, stripped, into target/wheels/ (or --out DIR).
#
#   bash scripts/build_wheel.sh [--out DIR] [--abi3 py39|py310]
#
# The workspace's .cargo/config.toml builds for the building machine's processor
# (target-cpu=native), so that the SIMD lanes (the `wide` crate) use AVX2/AVX-512; a wheel
# built that way dies of an illegal instruction on an older processor. This script builds the
# extension twice with RUSTFLAGS, which replaces the config's build.rustflags:
#
#   hexapod/_hexapod.abi3.so      -C target-cpu=x86-64      any x86-64 processor
#   hexapod/_v3/_hexapod.abi3.so  -C target-cpu=x86-64-v3   AVX2, FMA, BMI1/2 (Haswell, Zen)
#
# and ships both in one wheel; hexapod/__init__.py loads the v3 build when /proc/cpuinfo lists
# the v3 instructions (HEXAPOD_SIMD=baseline|v3 forces one; hexapod.SIMD_LEVEL says which).
# Both are built against the stable ABI (pyo3's abi3-py39 feature, for the wheel builds only;
# the source build is version-specific as before), so the wheel is
# hexapod-<version>-cp39-abi3-manylinux_2_35_x86_64.whl, for CPython 3.9 and later on glibc
# 2.35 or later (maturin tags the lowest manylinux the glibc symbols allow: those of the
# building machine, Debian 12's 2.36 here; an older glibc needs a manylinux container or
# zig). `--abi3 py310` drops Python 3.9 for faster calls: under the 3.9 stable ABI pyo3 takes
# the arguments as a tuple and a dict (no METH_FASTCALL) and reads every str argument and
# keyword name through a bytes copy (measured: +0.07 us a call, +0.3 us for
# fk(q, frame="hip")); under 3.10's calls cost what they do in a cp311 build.
#
# Each build has its own cargo target directory under target/wheel/ (other RUSTFLAGS than the
# config's would otherwise rebuild everything in the shared target/, and each other): two
# release builds from nothing (measured on two cores: 384 s and 334 s), then only what changed.
# maturin (>=1.9,<2) comes from $MATURIN, .venv/bin/maturin or PATH
# (`.venv/bin/pip install maturin`).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

out="target/wheels"
abi3="py39"
while [ $# -gt 0 ]; do
    case "$1" in
        --out) out="${2:?--out needs a directory}"; shift 2 ;;
        --out=*) out="${1#--out=}"; shift ;;
        --abi3) abi3="${2:?--abi3 needs py39 or py310}"; shift 2 ;;
        --abi3=*) abi3="${1#--abi3=}"; shift ;;
        -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
        *) echo "scripts/build_wheel.sh: unknown argument '$1' (--out DIR, --abi3 py39|py310)" >&2
           exit 2 ;;
    esac
done
case "$abi3" in
    py39|py310) ;;
    *) echo "scripts/build_wheel.sh: --abi3 is py39 or py310, not '$abi3'" >&2; exit 2 ;;
esac

maturin="${MATURIN:-}"
if [ -z "$maturin" ]; then
    if [ -x .venv/bin/maturin ]; then maturin=.venv/bin/maturin
    elif command -v maturin > /dev/null; then maturin=maturin
    else
        echo "scripts/build_wheel.sh: maturin not found (.venv/bin/pip install 'maturin>=1.9,<2')" >&2
        exit 1
    fi
fi
python="${PYTHON:-python3}"

work="target/wheel/parts"
rm -rf "$work"
mkdir -p "$work" "$out"

# build NAME TARGET-CPU: the wheel of one build into $work/NAME.
build() {
    local name="$1" cpu="$2" start=$SECONDS
    echo "== wheel build '$name' (-C target-cpu=$cpu)"
    CARGO_TARGET_DIR="$root/target/wheel/$name" RUSTFLAGS="-C target-cpu=$cpu" \
        "$maturin" build --release --strip --locked --quiet \
        -m crates/hexapod-py/Cargo.toml --features "pyo3/abi3-$abi3" --out "$work/$name"
    echo "   built in $((SECONDS - start)) s"
}
build baseline x86-64
build v3 x86-64-v3

# The baseline wheel plus the v3 extension as hexapod/_v3/, with its RECORD rewritten.
"$python" - "$work/baseline" "$work/v3" "$out" <<'EOF'
import base64
import hashlib
import pathlib
import re
import sys
import zipfile

baseline_dir, v3_dir, out = map(pathlib.Path, sys.argv[1:])
[baseline] = baseline_dir.glob("*.whl")
[v3] = v3_dir.glob("*.whl")
if baseline.name != v3.name:
    sys.exit(f"the two builds made different wheels: {baseline.name}, {v3.name}")
extension = re.compile(r"hexapod/_hexapod\.[^/]*\.so")


def only_extension(wheel):
    names = [n for n in wheel.namelist() if extension.fullmatch(n)]
    # An extension left in python/hexapod/ by `maturin develop` must not ride along.
    if len(names) != 1:
        sys.exit(f"{wheel.filename}: expected one hexapod/_hexapod.*.so, found {names}")
    return names[0]


def record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}\n"


target = out / baseline.name
with zipfile.ZipFile(baseline) as base, zipfile.ZipFile(v3) as fast:
    base_ext, fast_ext = only_extension(base), only_extension(fast)
    [record] = [n for n in base.namelist() if n.endswith(".dist-info/RECORD")]
    fast_info = fast.getinfo(fast_ext)
    fast_info.filename = "hexapod/_v3/" + fast_ext.split("/")[-1]
    entries = [(info, base.read(info)) for info in base.infolist() if info.filename != record]
    at = next(i for i, (info, _) in enumerate(entries) if info.filename == base_ext) + 1
    entries.insert(at, (fast_info, fast.read(fast_ext)))
    record_info = base.getinfo(record)
    lines = "".join(record_line(info.filename, data) for info, data in entries)
    lines += f"{record},,\n"
    partial = target.with_suffix(".partial")
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as wheel:
        for info, data in entries:
            wheel.writestr(info, data, compress_type=zipfile.ZIP_DEFLATED)
        wheel.writestr(record_info, lines.encode(), compress_type=zipfile.ZIP_DEFLATED)
    partial.replace(target)
    sizes = {name: base.getinfo(name).file_size for name in [base_ext]}
    sizes[fast_info.filename] = fast_info.file_size
for name, size in sizes.items():
    print(f"   {name}: {size / 1e6:.1f} MB")
print(f"== {target} ({target.stat().st_size / 1e6:.1f} MB)")
EOF
rm -rf "$work"
