# Where the trajectory node's mission is: published on `mission/status` at every change of
# mission or state and once a second, latched (transient local, depth 1), so that a late
# subscriber gets the last one.

string STATE_NONE=none        # no mission yet
string STATE_RUNNING=running  # on its join, a line or leg, a turn
string STATE_PAUSED=paused    # ~/pause: braking, then holding where it came to rest
string STATE_HOLDING=holding  # at the end (or cancelled): station keeping

std_msgs/Header header        # stamp: the node's clock; frame_id: the odom frame
uint32 mission                # missions taken so far (0: none)
string kind                   # survey, route, goto, line, hold
string state                  # one of STATE_*
int32 line                    # the line or leg the reference is on or heading to (1-based; 0: none)
float64 along_line_m          # [m] the reference's distance along that line
float64 cross_track_m         # [m] the boat's distance from its reference (NaN: no odometry)
float64 time_to_go_s          # [s] until the plan's end (then holding)
uint32 replans                # times the rest was planned again from where the boat was
string message                # the last refusal or warning, one line (empty: none)
