"""The portable wheel of scripts/build_wheel.sh, installed into a fresh virtual environment:
its two builds of the extension (any x86-64, and x86-64-v3) both load, the import picks the
processor's, and both compute the same as each other.

Runs when the wheel is there: $HEXAPOD_WHEEL, or the newest target/wheels/hexapod-*.whl that
holds a hexapod/_v3/ build (scripts/test.sh builds it); skipped otherwise. Installing needs
numpy from PyPI (the version of this environment's).
"""

import base64
import hashlib
import json
import os
import pathlib
import re
import subprocess
import sys
import zipfile

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).parents[2]
V3_FLAGS = {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}


def portable_wheel():
    """The wheel under test, or None."""
    given = os.environ.get("HEXAPOD_WHEEL")
    if given:
        return pathlib.Path(given)
    wheels = sorted(ROOT.glob("target/wheels/hexapod-*.whl"), key=lambda p: p.stat().st_mtime)
    for wheel in reversed(wheels):
        with zipfile.ZipFile(wheel) as z:
            if any(n.startswith("hexapod/_v3/") for n in z.namelist()):
                return wheel
    return None


WHEEL = portable_wheel()
pytestmark = pytest.mark.skipif(
    WHEEL is None,
    reason="no portable wheel: HEXAPOD_WHEEL unset and no target/wheels/hexapod-*.whl with a "
    "hexapod/_v3/ build (bash scripts/build_wheel.sh makes one)",
)


def has_v3():
    """Whether this machine's processors list the x86-64-v3 instructions."""
    try:
        lines = [l for l in open("/proc/cpuinfo") if l.startswith("flags")]
    except OSError:
        return False
    return bool(lines) and all(V3_FLAGS <= set(l.partition(":")[2].split()) for l in lines)


# The computation each build runs, printed as JSON (floats as repr: exact).
PROBE = r"""
import json, hexapod, numpy as np
robot = hexapod.Robot()
stand = robot.standing_pose()
q = stand + 0.1 * np.sin(np.arange(18.0))
dyn = hexapod.Dynamics(robot)
cfg = dyn.neutral()
cfg[7:] = q
v = 0.3 * np.cos(np.arange(float(dyn.nv)))
walk = hexapod.rollout(robot, duration=0.2, engine="native")
batch = hexapod.Batch(2, engine="native")
for _ in range(20):
    obs = batch.step(np.zeros((2, 18)))
out = {
    "level": hexapod.SIMD_LEVEL,
    "extension": hexapod._hexapod.__file__,
    "fk": robot.fk(stand),
    "ik": robot.ik(robot.fk(q)),
    "mass_matrix": dyn.mass_matrix(cfg),
    "nonlinear_effects": dyn.nonlinear_effects(cfg, v),
    "walk_q": walk["q"][-1],
    "walk_base": walk["base_position"][-1],
    "batch_q": np.asarray(obs["q"]),
}
print(json.dumps({k: (x.tolist() if isinstance(x, np.ndarray) else x) for k, x in out.items()}))
"""


@pytest.fixture(scope="module")
def venv_python(tmp_path_factory):
    """The python of a fresh venv with the wheel (no dependencies) and this numpy."""
    where = tmp_path_factory.mktemp("wheel-venv")
    subprocess.run([sys.executable, "-m", "venv", str(where)], check=True)
    python = where / "bin" / "python"
    pip = [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    subprocess.run([*pip, "--no-deps", str(WHEEL)], check=True)
    subprocess.run([*pip, f"numpy=={np.__version__}"], check=True)
    return python


def run(python, simd=None, code=PROBE):
    env = {k: v for k, v in os.environ.items() if k not in ("HEXAPOD_SIMD", "PYTHONPATH")}
    if simd is not None:
        env["HEXAPOD_SIMD"] = simd
    # Outside the repository, so that only the installed package can be imported.
    return subprocess.run([str(python), "-c", code], env=env, cwd=python.parents[1],
                          capture_output=True, text=True)


def probe(python, simd=None):
    done = run(python, simd)
    assert done.returncode == 0, (simd, done.returncode, done.stderr[-3000:])
    return json.loads(done.stdout)


def test_the_wheel_is_abi3_with_both_builds_and_a_true_record():
    assert re.fullmatch(r"hexapod-.+-cp3\d+-abi3-(manylinux_\d+_\d+|linux)_x86_64\.whl", WHEEL.name)
    with zipfile.ZipFile(WHEEL) as z:
        names = set(z.namelist())
        assert {"hexapod/_hexapod.abi3.so", "hexapod/_v3/_hexapod.abi3.so"} <= names, names
        assert not [n for n in names if n.endswith(".so") and "cpython" in n], names
        [record] = [n for n in names if n.endswith(".dist-info/RECORD")]
        rows = [line.split(",") for line in z.read(record).decode().splitlines()]
        assert {r[0] for r in rows} == names
        for name, digest, size in rows:
            if name == record:
                assert digest == size == ""
                continue
            data = z.read(name)
            sha = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
            assert (digest, int(size)) == (f"sha256={sha}", len(data)), name


def test_the_import_picks_the_processors_build(venv_python):
    default = probe(venv_python)
    expected = "x86-64-v3" if has_v3() else "x86-64"
    assert default["level"] == expected
    assert ("/_v3/" in default["extension"]) == (expected == "x86-64-v3")
    print(f"default build: {default['level']} ({default['extension']})")


def test_both_builds_load_and_agree(venv_python):
    baseline = probe(venv_python, "baseline")
    assert baseline["level"] == "x86-64"
    assert "/_v3/" not in baseline["extension"]
    assert pathlib.Path(baseline["extension"]).name == "_hexapod.abi3.so"
    if not has_v3():
        pytest.skip("this processor lacks x86-64-v3 (AVX2, FMA...): the v3 build cannot run")
    v3 = probe(venv_python, "v3")
    assert v3["level"] == "x86-64-v3"
    assert pathlib.Path(v3["extension"]).parent.name == "_v3"
    print(f"builds: {baseline['level']} and {v3['level']}")
    # The v3 build rounds differently where the lanes use FMA (the mass matrix differs by
    # 7e-18): one call agrees to 1e-12, and so do 20 steps of the batch (8e-15 apart); the
    # walk's 700 steps of contact dynamics grow the difference to about 2e-11 (measured),
    # hence 1e-9 there.
    tolerance = dict.fromkeys(("fk", "ik", "mass_matrix", "nonlinear_effects", "batch_q"), 1e-12)
    tolerance.update(walk_q=1e-9, walk_base=1e-9)
    for key, tol in tolerance.items():
        a, b = np.array(baseline[key]), np.array(v3[key])
        assert a.shape == b.shape and np.isfinite(a).all(), key
        np.testing.assert_allclose(a, b, rtol=0, atol=tol, err_msg=key)


def test_a_bad_hexapod_simd_fails_the_import(venv_python):
    done = run(venv_python, "avx512", "import hexapod")
    assert done.returncode != 0 and "HEXAPOD_SIMD" in done.stderr, done.stderr
