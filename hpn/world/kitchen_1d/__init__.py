"""The 1-D kitchen's worlds: its observed state, the kinematic twin and the side-view pymunk counter."""
