"""SROS2 enclaves of the graph's nodes: one per node, `/heol_usv/<node name>`, what
boat.launch.py passes as `--enclave` and what `sros2_policy` writes a policy for."""

#: the root of the package's enclaves in a keystore
ENCLAVE_ROOT = "/heol_usv"


def enclave(node_name: str) -> str:
    """The enclave of the node `node_name` (its name, not its namespace: one keystore
    serves every vessel of a fleet)."""
    return f"{ENCLAVE_ROOT}/{node_name}"


#: the environment a secured process needs (ROS 2's own variables), given the keystore
def security_env(keystore: str) -> dict[str, str]:
    return {"ROS_SECURITY_KEYSTORE": keystore, "ROS_SECURITY_ENABLE": "true",
            "ROS_SECURITY_STRATEGY": "Enforce"}
