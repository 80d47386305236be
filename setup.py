from glob import glob

from setuptools import setup

package_name = "heol_usv_ros"

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name, "sim_node"],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="heol_usv_ros maintainers",
    maintainer_email="maintainers@heol-usv.org",
    description="HEOL guidance and control of unmanned surface vehicles",
    license="Apache-2.0",
    tests_require=["pytest"],
    entry_points={
        "console_scripts": [
            "heol-usv = heol_usv_ros.cli:main",
            "sim = sim_node.node:main",
            "guidance = heol_usv_ros.guidance_node:main",
            "autopilot = heol_usv_ros.autopilot_node:main",
            "trajectory = heol_usv_ros.trajectory_node:main",
            "recorder = heol_usv_ros.recorder_node:main",
            "allocator = heol_usv_ros.allocator_node:main",
            "guidance_flatness_pid = heol_usv_ros.guidance_node:main_flatness_pid",
            "guidance_los = heol_usv_ros.los_node:main",
        ],
    },
)
