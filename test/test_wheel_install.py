"""The demo from a wheel install: no source tree, no pytest, config from ``<prefix>/share``.

Builds the wheel from a copy of the sources, installs it (no dependencies) into a fresh venv
whose dependencies are this venv's site-packages (a path line in a .pth, so this venv's own
editable install is not loaded), and runs ``skidsteer_sim.cli.demo`` there with pytest made
unimportable.
"""

from __future__ import annotations

import shutil
import site as site_module
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

from skidsteer_sim.testing.process import next_domain_id, ros_environment

REPOSITORY = Path(__file__).resolve().parent.parent
NOT_SOURCES = shutil.ignore_patterns(".venv", ".git", "out", "build", "install", "log",
                                     "*.egg-info", "__pycache__", ".*_cache")  # fmt: skip

pytestmark = pytest.mark.process


def run(command: list[str], **options: object) -> subprocess.CompletedProcess[str]:
    result = subprocess.run(
        command, capture_output=True, text=True, timeout=300, check=False, **options
    )  # type: ignore[call-overload]
    assert result.returncode == 0, f"{command}:\n{result.stdout}{result.stderr}"
    return result  # type: ignore[no-any-return]


@pytest.fixture(scope="module")
def wheel_python(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The python of a fresh venv with the project installed from its wheel."""
    root = tmp_path_factory.mktemp("wheel_install")
    sources = root / "sources"
    shutil.copytree(REPOSITORY, sources, ignore=NOT_SOURCES)
    run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "--no-build-isolation",
         "--wheel-dir", str(root / "dist"), str(sources)])  # fmt: skip
    venv = root / "venv"
    run([sys.executable, "-m", "venv", "--without-pip", str(venv)])
    python = venv / "bin" / "python"
    site = Path(run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"])
                .stdout.strip())  # fmt: skip
    # Every site directory of this venv, the system's too where it uses them (a ROS install's
    # venv takes PyYAML and numpy from the system).
    directories = [sysconfig.get_path("purelib"), *site_module.getsitepackages()]
    (site / "dependencies_from_the_test_venv.pth").write_text("\n".join(directories) + "\n")
    wheel = next((root / "dist").glob("skidsteer_sim-*.whl"))
    run([sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet",
         "--no-deps", "--no-index", str(wheel)])  # fmt: skip
    return python


def test_the_wheel_installs_the_config_under_share(wheel_python: Path) -> None:
    share = wheel_python.parent.parent / "share" / "skidsteer_sim" / "config"
    assert (share / "skidsteer_sim.yaml").is_file()
    assert (share / "scenarios" / "paper_left_turn.yaml").is_file()
    assert (share / "robots" / "husky.yaml").is_file()


def test_the_demo_runs_from_the_wheel_without_pytest(wheel_python: Path, tmp_path: Path) -> None:
    code = (
        "import sys\nsys.modules['pytest'] = None\n"
        "import skidsteer_sim\nprint('package:', skidsteer_sim.__file__)\n"
        "from skidsteer_sim.cli.demo import main\n"
        f"raise SystemExit(main(['--output', {str(tmp_path / 'out')!r}]))\n"
    )
    result = run([str(wheel_python), "-c", code], cwd=tmp_path,
                 env=ros_environment(next_domain_id()))  # fmt: skip
    prefix = str(wheel_python.parent.parent)
    assert f"package: {prefix}" in result.stdout  # the wheel's copy, not the source tree
    assert f"--params-file {prefix}/share/skidsteer_sim/config/skidsteer_sim.yaml" in result.stdout
    assert "model parameters: recorded in the bag" in result.stdout
    assert "bag:" in result.stdout and list((tmp_path / "out").glob("*_analysis/run.png"))


def test_the_interface_build_is_a_command_of_the_installed_package(
    wheel_python: Path, tmp_path: Path
) -> None:
    """The /tf-off hint names skidsteer_sim_build_interfaces: a pip install has it and its sources.

    (Its build itself runs in test_packaging, through tools/build_interfaces.sh.)
    """
    command = wheel_python.parent / "skidsteer_sim_build_interfaces"
    assert command.is_file()
    bare = tmp_path / "bare"  # an environment without tf2_msgs and robot_localization
    run([sys.executable, "-m", "venv", "--without-pip", str(bare)])
    result = run([str(command), "--dry-run", "--prefix", str(bare)])
    sources = Path(
        run([str(wheel_python), "-c", "import skidsteer_sim; print(skidsteer_sim.__file__)"],
            cwd=tmp_path).stdout.strip()
    ).parent / "interfaces"  # fmt: skip
    assert f"would build tf2_msgs, robot_localization from {sources} into" in result.stdout
    assert sources.is_relative_to(wheel_python.parent.parent)  # the wheel's copy
    for definition in ("tf2_msgs/msg/TFMessage.msg", "robot_localization/srv/SetPose.srv",
                       "tf2_msgs/CMakeLists.txt", "interface_package.cmake"):  # fmt: skip
        assert (sources / definition).is_file(), definition
