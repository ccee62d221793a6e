"""`pip install ./python` in a fresh venv, offline (--no-build-isolation --no-index: setuptools, wheel and numpy
from the system through --system-site-packages), from this build (ATTITUDE_BUILD_DIR); then, from another
folder and with no ATTITUDE_* variable or PYTHONPATH, `import attitude` loads the library inside the venv,
finds the plugins installed with it, reads and scores the BROAD trial, and `python -m attitude` runs the
program. Exit 77 (CTest: skipped) when venv, pip, setuptools, wheel or numpy are missing.

usage: pip_install.py BUILD_DIR WORK_DIR
"""
import os
import shutil
import subprocess
import sys

build, work = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
repo = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
for mod in ("venv", "pip", "setuptools", "wheel", "numpy"):
    if subprocess.call([sys.executable, "-c", "import " + mod], stderr=subprocess.DEVNULL) != 0:
        print("SKIPPED: %s has no %s (Debian: python3-venv python3-pip python3-setuptools python3-wheel "
              "python3-numpy)" % (sys.executable, mod))
        sys.exit(77)

shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
venv = os.path.join(work, "venv")
subprocess.check_call([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", venv])
py = os.path.join(venv, "bin", "python")
env = {k: v for k, v in os.environ.items() if not k.startswith("ATTITUDE_") and k not in ("PYTHONPATH",)}
env["ATTITUDE_BUILD_DIR"] = build
env["PIP_NO_INDEX"] = "1"
env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
# The system's pip, run by the venv's interpreter: it installs into the venv.
src = os.path.join(work, "src")
shutil.copytree(os.path.join(repo, "python"), src, symlinks=False,
                ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
# setup.py builds from the repository around it; a copy points there through ATTITUDE_BUILD_DIR only.
rc = subprocess.call([py, "-m", "pip", "install", "--no-build-isolation", "--no-index", src], env=env)
if rc != 0:
    print("FAILED: pip install exited %d" % rc)
    sys.exit(1)

del env["ATTITUDE_BUILD_DIR"]
check = r'''
import os, sys
import attitude
lib = attitude.library_path()
assert lib.startswith(sys.prefix), (lib, sys.prefix)
assert attitude.__version__ == attitude.version(), (attitude.__version__, attitude.version())
assert os.path.isfile(os.path.join(os.path.dirname(attitude.__file__), "py.typed"))
ids = [f.id for f in attitude.Host().filters]
assert "madgwick" in ids and "vqf" in ids, ids
rec = attitude.read_broad(sys.argv[1])
with attitude.Host() as h:
    s = rec.score(rec.estimate(h.create("madgwick", rate_hz=rec.rate_hz, params={"beta": 0.05})))
assert s["n"] > 30000 and 0 < s["total_rmse"] < 10, s
print("ok", lib, len(ids), "filters, madgwick total %.3f deg" % s["total_rmse"])
'''
trial = os.path.join(repo, "datasets", "broad", "01_undisturbed_slow_rotation_A.mat")
rc = subprocess.call([py, "-c", check, trial], env=env, cwd=work)
if rc != 0:
    print("FAILED: the installed package")
    sys.exit(1)
out = subprocess.run([py, "-m", "attitude", "describe", "madgwick"], env=env, cwd=work, stdout=subprocess.PIPE,
                     stderr=subprocess.STDOUT, universal_newlines=True)
if out.returncode != 0 or "beta" not in out.stdout:
    print("FAILED: python -m attitude describe madgwick (%d): %s" % (out.returncode, out.stdout))
    sys.exit(1)
print("pip install test passed")
