"""A node's six parameter services, as rclpy's own `ParameterService` answers them, with one
rule on the whole of a call: a SetParameters request that touches `armed` and a
safety-critical parameter is refused whole (`runtime.same_call_refusal`).

rclpy applies a SetParameters request one parameter at a time, so [armed: false,
odom_timeout_s: 60, armed: true] passed every per-parameter check (disarmed, loosened while
disarmed, armed again), and no public hook sees the request whole. The nodes start without
rclpy's services (`start_parameter_services: False`) and serve these, built on the Node's
public parameter API only.
"""

from __future__ import annotations

from collections.abc import Callable

from rcl_interfaces.msg import ListParametersResult, SetParametersResult
from rcl_interfaces.srv import (
    DescribeParameters,
    GetParameters,
    GetParameterTypes,
    ListParameters,
    SetParameters,
    SetParametersAtomically,
)
from rclpy.exceptions import ParameterNotDeclaredException, ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_parameters


class ParameterServices:
    """`~/describe_parameters`, `~/get_parameters`, `~/get_parameter_types`,
    `~/list_parameters`, `~/set_parameters`, `~/set_parameters_atomically` of `node`;
    `refusal(names)` refuses a SetParameters call whole (None: each parameter is set on
    its own, as rclpy does)."""

    def __init__(self, node: Node,
                 refusal: Callable[[set[str]], SetParametersResult | None]):
        self.node, self.refusal = node, refusal
        for srv, name, callback in (
                (DescribeParameters, "describe_parameters", self._describe),
                (GetParameters, "get_parameters", self._get),
                (GetParameterTypes, "get_parameter_types", self._types),
                (ListParameters, "list_parameters", self._list),
                (SetParameters, "set_parameters", self._set),
                (SetParametersAtomically, "set_parameters_atomically", self._set_atomically)):
            node.create_service(srv, f"~/{name}", callback, qos_profile=qos_profile_parameters)

    def _describe(self, request, response):
        try:
            response.descriptors = [self.node.describe_parameter(n) for n in request.names]
        except ParameterNotDeclaredException:
            response.descriptors = []  # rclpy's answer: none when one is not declared
        return response

    def _get(self, request, response):
        try:
            response.values = [self.node.get_parameter(n).get_parameter_value()
                               for n in request.names]
        except (ParameterNotDeclaredException, ParameterUninitializedException):
            response.values = []
        return response

    def _types(self, request, response):
        try:
            response.types = [self.node.get_parameter_type(n) for n in request.names]
        except ParameterNotDeclaredException:
            response.types = []
        return response

    def _list(self, request, response):
        try:
            response.result = self.node.list_parameters(request.prefixes, request.depth)
        except (TypeError, ValueError):
            response.result = ListParametersResult()
        return response

    def _set(self, request, response):
        refused = self.refusal({p.name for p in request.parameters})
        if refused is not None:
            response.results = [refused for _ in request.parameters]
            return response
        response.results = [self._set_one([Parameter.from_parameter_msg(p)])
                            for p in request.parameters]
        return response

    def _set_atomically(self, request, response):
        response.result = self._set_one([Parameter.from_parameter_msg(p)
                                          for p in request.parameters])
        return response

    def _set_one(self, params: list[Parameter]) -> SetParametersResult:
        try:
            return self.node.set_parameters_atomically(params)
        except ParameterNotDeclaredException as exc:
            return SetParametersResult(successful=False, reason=str(exc))
