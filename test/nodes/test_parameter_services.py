"""The nodes' parameter services (`nodes/parameter_services.py`, built on the Node's public
API) answer as rclpy's own ParameterService does, request by request, on a node of each
kind with the same parameters (the whole-call refusal: test_parameter_locks)."""

from __future__ import annotations

from service_calls import call


def test_the_parameter_services_answer_as_rclpys_own(ros_env):
    import rclpy
    from rcl_interfaces.msg import ParameterDescriptor, ParameterType, SetParametersResult
    from rcl_interfaces.srv import (
        DescribeParameters,
        GetParameters,
        GetParameterTypes,
        ListParameters,
        SetParameters,
        SetParametersAtomically,
    )
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from heol_usv_ros.nodes.parameter_services import ParameterServices

    rclpy.init(args=[])
    try:
        nodes = {}
        for name, ours in (("ours", True), ("theirs", False)):
            n = rclpy.create_node(name, start_parameter_services=not ours)
            n.declare_parameter("gain", 2.0, ParameterDescriptor(description="a gain [1]"))
            n.declare_parameter("label", "a")
            n.declare_parameter("armed", False)
            n.declare_parameter("odom_timeout_s", 0.5)
            n.add_on_set_parameters_callback(  # a node's own refusal, passed through
                lambda ps: SetParametersResult(
                    successful=all(p.name != "label" or p.value != "bad" for p in ps),
                    reason="label: bad"))
            if ours:
                ParameterServices(n, lambda names: None)
            nodes[name] = n
        client = rclpy.create_node("asker")
        ex = SingleThreadedExecutor()
        for n in (*nodes.values(), client):
            ex.add_node(n)

        def both(srv, service, request):
            return [call(client, ex, srv, f"/{n}/{service}", request) for n in nodes]

        def msg(name, value):
            return Parameter(name, value=value).to_parameter_msg()

        for names in (["gain", "label"], ["gain", "nothing"], []):
            ours, theirs = both(DescribeParameters, "describe_parameters",
                                DescribeParameters.Request(names=names))
            assert ours.descriptors == theirs.descriptors, names
            ours, theirs = both(GetParameters, "get_parameters",
                                GetParameters.Request(names=names))
            assert ours.values == theirs.values, names
            ours, theirs = both(GetParameterTypes, "get_parameter_types",
                                GetParameterTypes.Request(names=names))
            assert list(ours.types) == list(theirs.types), names
        assert list(ours.types) == [] and len(both(
            GetParameterTypes, "get_parameter_types",
            GetParameterTypes.Request(names=["gain"]))[0].types) == 1
        for prefixes, depth in (([], 0), (["ga"], 1)):
            ours, theirs = both(ListParameters, "list_parameters",
                                ListParameters.Request(prefixes=prefixes, depth=depth))
            assert sorted(ours.result.names) == sorted(theirs.result.names)
        for params in ([msg("gain", 3.0)], [msg("gain", "text")], [msg("nothing", 1.0)],
                       [msg("label", "bad"), msg("gain", 4.0)]):
            ours, theirs = both(SetParameters, "set_parameters",
                                SetParameters.Request(parameters=params))
            assert [(r.successful, r.reason) for r in ours.results] == [
                (r.successful, r.reason) for r in theirs.results], params
            ours, theirs = both(SetParametersAtomically, "set_parameters_atomically",
                                SetParametersAtomically.Request(parameters=params))
            assert (ours.result.successful, ours.result.reason) == (
                theirs.result.successful, theirs.result.reason), params
        assert nodes["ours"].get_parameter("gain").value == nodes["theirs"].get_parameter(
            "gain").value == 4.0
        assert ParameterType.PARAMETER_DOUBLE == both(
            GetParameterTypes, "get_parameter_types",
            GetParameterTypes.Request(names=["gain"]))[0].types[0]
        for n in (*nodes.values(), client):
            n.destroy_node()
    finally:
        rclpy.try_shutdown()
