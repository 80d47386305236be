from glob import glob

from setuptools import setup

package_name = "heol_usv_ros"
SUBPACKAGES = ("model", "control", "mission", "contract", "nodes", "tools")

setup(
    name=package_name,
    version="0.1.0",
    packages=[package_name, *(f"{package_name}.{sub}" for sub in SUBPACKAGES), "sim_node"],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml"]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/config/campaigns", glob("config/campaigns/*.yaml")),
        ("share/" + package_name + "/config/viz", glob("config/viz/*")),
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
            "heol-usv = heol_usv_ros.tools.cli:entry",
            "sim = sim_node.node:main",
            "guidance = heol_usv_ros.nodes.guidance:main",
            "autopilot = heol_usv_ros.nodes.autopilot:main",
            "trajectory = heol_usv_ros.nodes.trajectory:main",
            "recorder = heol_usv_ros.nodes.recorder:main",
            "allocator = heol_usv_ros.nodes.allocator:main",
            "guidance_flatness_pid = heol_usv_ros.nodes.guidance:main_flatness_pid",
            "guidance_los = heol_usv_ros.nodes.guidance:main_los",
            "gnss_odometry = heol_usv_ros.nodes.gnss_odometry:main",
            "viewer = heol_usv_ros.nodes.viewer:main",
            "foxglove_view = heol_usv_ros.nodes.foxglove_view:main",
            "ned_odometry = heol_usv_ros.nodes.ned_odometry:main",
            "normalised_wrench = heol_usv_ros.nodes.normalised_wrench:main",
            "controllers = heol_usv_ros.nodes.composed:main",
            "sros2_policy = heol_usv_ros.nodes.sros2_policy:main",
            "vessel_status = heol_usv_ros.nodes.vessel_status:main",
        ],
    },
)
