"""One status per vessel (issue 38): the worst node's level, each node not OK named with its
own message, a silent node an ERROR, all OK said in one line."""

from heol_usv_ros.contract.vessel_summary import ERROR, OK, WARN, Report, summary


def test_the_vessel_is_its_worst_node_and_names_who():
    reports = {"/usv1/guidance": Report(OK, "commanding", 10.0),
               "/usv1/allocator": Report(WARN, "manual: the operator drives", 10.2),
               "/usv1/gnss_odometry": Report(ERROR, "no fix for 1.2 s", 10.1)}
    level, message, values = summary(reports, 10.5)
    assert level == ERROR
    assert message == ("gnss_odometry ERROR: no fix for 1.2 s; "
                       "allocator WARN: manual: the operator drives")
    assert values == {"allocator": "WARN", "gnss_odometry": "ERROR", "guidance": "OK"}


def test_all_ok_is_one_line_and_a_silent_node_is_an_error():
    reports = {"/usv1/guidance": Report(OK, "commanding", 10.0),
               "/usv1/autopilot": Report(OK, "commanding", 6.0)}
    assert summary(reports, 8.0) == (OK, "all 2 nodes OK", {"autopilot": "OK",
                                                             "guidance": "OK"})
    level, message, _ = summary(reports, 10.0, stale_s=3.0)
    assert level == ERROR and message == "autopilot ERROR: no report for 4 s (node down?)"
    assert summary({}, 0.0)[0] == WARN
