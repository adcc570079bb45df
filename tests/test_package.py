"""One package name: `import opspace` gives opspace.systems, .diagrams, .reports and .models, and
nothing else of the project is importable at the top level."""

import pathlib
import subprocess
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run_python(code: str, cwd) -> subprocess.CompletedProcess:
    # From another folder than the checkout: only what is installed is importable.
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_opspace_is_the_one_package(tmp_path):
    result = run_python(
        "import importlib.metadata, opspace, opspace.systems.servo, opspace.diagrams.builder, "
        "opspace.reports.run_report, opspace.models\n"
        "print(opspace.__version__ == importlib.metadata.version('opspace'))\n"
        "print(opspace.models.PACKAGE_XML.is_file())\n",
        tmp_path,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["True", "True"]
    for name in ("systems", "diagrams", "reports", "models"):
        result = run_python(f"import {name}", tmp_path)
        assert result.returncode != 0 and f"No module named '{name}'" in result.stderr, (name, result.stderr)


def test_every_subpackage_is_installed():
    """pyproject.toml lists the packages by hand (package-dir maps opspace to the checkout): every
    folder that is a package must be in the list, or an install would leave it out."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(config["packages"])
    found = {"opspace"} | {
        "opspace." + ".".join(init.parent.relative_to(ROOT).parts)
        for top in ("systems", "diagrams", "reports", "models")
        for init in (ROOT / top).rglob("__init__.py")
    }
    assert listed == found
