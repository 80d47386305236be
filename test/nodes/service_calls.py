"""Service calls from the tests, as a careful client makes them over Fast DDS.

`wait_for_service` returns once the server's request reader is matched, not once the
server has matched the client's response reader; a request served in that gap has its
response dropped, and the future never completes (seen once in CI on
`/guidance/get_state`; ros2/rclcpp#2760 and MarcoMatteoBassa/reproduce_client_bug describe
the same: "called again after the timeout, it will usually respond"). So an idempotent
request is sent again every `attempt_s` until one answer arrives. A request that is not
idempotent (a lifecycle transition) goes once (`attempt_s=None`), after a request that
changes nothing has had one answer from the same service, which proves both directions
matched.
"""

from __future__ import annotations

import time


def call(node, executor, srv_type, name: str, request, timeout_s: float = 20.0,
         attempt_s: float | None = 2.0):
    """The response of `name` to `request`, spinning `executor`. The request is sent again
    every `attempt_s` [s] while no answer has come (None: sent once); AssertionError
    naming the service after `timeout_s` [s]."""
    client = node.create_client(srv_type, name)
    try:
        assert client.wait_for_service(timeout_sec=timeout_s), f"{name} never came"
        deadline = time.monotonic() + timeout_s
        futures = [client.call_async(request)]
        sent = time.monotonic()
        while time.monotonic() < deadline:
            for f in futures:
                if f.done():
                    return f.result()
            if attempt_s is not None and time.monotonic() - sent > attempt_s:
                futures.append(client.call_async(request))
                sent = time.monotonic()
            executor.spin_once(timeout_sec=0.05)
        raise AssertionError(f"{name} did not answer in {timeout_s} s "
                             f"({len(futures)} requests sent)")
    finally:
        node.destroy_client(client)

