"""The compiled kernels' cache is dropped when any kernel source changes (numba alone checks only a function's
own file, and linear.py's loops inline nonlinear.py's functions)."""

import shutil
from pathlib import Path

import aarb_env.kernel
from aarb_env.kernel.cache import SOURCES, drop_stale


def _fake_cache(folder: Path) -> list[Path]:
    cache = folder / "__pycache__"
    cache.mkdir(exist_ok=True)
    files = [cache / "linear.step_nonlinear-269.py311.nbi", cache / "linear.step_nonlinear-269.py311.1.nbc",
             cache / "nonlinear._derivative-151.py311.nbi"]
    for f in files:
        f.write_bytes(b"compiled")
    return files


def test_an_edit_of_either_kernel_file_drops_the_cache_and_nothing_else_does(tmp_path):
    for name in SOURCES:
        shutil.copy(Path(aarb_env.kernel.__file__).parent / name, tmp_path / name)
    other = tmp_path / "__pycache__" / "simulator.cpython-311.pyc"
    files = _fake_cache(tmp_path)
    other.write_bytes(b"bytecode")
    assert drop_stale(tmp_path) and not any(f.exists() for f in files)  # no record yet: what is there is unknown
    files = _fake_cache(tmp_path)
    assert not drop_stale(tmp_path) and all(f.exists() for f in files)  # same sources: kept
    source = tmp_path / "nonlinear.py"
    source.write_text(source.read_text() + "\n# an edit\n")
    assert drop_stale(tmp_path) and not any(f.exists() for f in files)  # the inlined file changed: all dropped
    assert other.exists()
