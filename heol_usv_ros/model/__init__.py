"""The vessel both sides of the contract share: 3-DOF parameters, twin thrusters, limits."""
