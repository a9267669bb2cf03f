"""ament_python package skidsteer_sim (also installable with pip, see README.md)."""

from glob import glob

from setuptools import find_packages, setup

package_name = "skidsteer_sim"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    # The interface definitions skidsteer_sim_build_interfaces builds (the wheels lack them).
    package_data={
        package_name: [
            "py.typed",
            "interfaces/*.cmake",
            "interfaces/*/CMakeLists.txt",
            "interfaces/*/package.xml",
            "interfaces/*/msg/*.msg",
            "interfaces/*/srv/*.srv",
        ]
    },
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/scenarios", glob("config/scenarios/*.yaml")),
        ("share/" + package_name + "/config/robots", glob("config/robots/*.yaml")),
    ],
    python_requires=">=3.11",
    install_requires=["setuptools", "numpy", "scipy", "numba>=0.60", "pyyaml", "rosbags>=0.10"],
    extras_require={
        "analysis": ["matplotlib", "mcap"],  # figures; recovering an MCAP bag
        # ROS 2 Jazzy's Python stack from PyPI, for machines without a ROS install.
        "ros": ["ros-jazzy-rclpy[fastrtps]==7.1.6", "ros-jazzy-common-interfaces==5.3.6"],
        "test": [
            "pytest",
            "pytest-timeout",
            "pytest-xdist",  # make test runs the suite in one worker per core
            "wheel",  # test_wheel_install builds the wheel without build isolation
            "pyyaml",
            "types-PyYAML",
            "matplotlib",
            "ruff",
            "mypy",
            "colcon-common-extensions",
            "mcap",
            "mcap-ros2-support",
            "yourdfpy",  # a maintained URDF parser, for test_description
            "markdown-it-py",  # a CommonMark parser, for test_readme
        ],
    },
    zip_safe=True,
    maintainer="skidsteer_sim maintainers",
    maintainer_email="maintainers@skidsteer-sim.invalid",
    description="Skid-steer UGV dynamics simulator with slip and skid (ROS 2 Jazzy node).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "skidsteer_sim_node = skidsteer_sim.node_entry_point:main",
            "skidsteer_sim_analyze = skidsteer_sim.cli.analyze:main",
            "skidsteer_sim_track_table = skidsteer_sim.cli.track_table:main",
            "skidsteer_sim_urdf = skidsteer_sim.cli.urdf:main",
            "skidsteer_sim_recover_bag = skidsteer_sim.cli.recover_bag:main",
            "skidsteer_sim_play = skidsteer_sim.cli.play:main",
            "skidsteer_sim_drive = skidsteer_sim.cli.drive:main",
            "skidsteer_sim_calibrate = skidsteer_sim.cli.calibrate:main",
            "skidsteer_sim_build_interfaces = skidsteer_sim.cli.build_interfaces:main",
        ],
        "pytest11": [
            "skidsteer_sim = skidsteer_sim.testing.plugin",
        ],
    },
)
