"""The mission layer (ROS-free): survey lines, routes and go-to-and-hold become a timed,
curvature-continuous flat-output reference sized from the vessel's declared limits.

- `curves`: straight lines, clothoids, arcs and a quintic join, chained by arc length;
- `turns`: the turns between survey lines (outside their ends) and at route corners;
- `limits`: what the vessel declares (cruise speed, accelerations, yaw rate) and the
  turn curvature and sharpness that follow;
- `inputs`: waypoints checked and read as lines, a route or a goal;
- `plan`: the join from the boat, the whole path, its timing and the hold at the end.
"""
