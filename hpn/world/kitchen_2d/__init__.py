"""The 2-D kitchen's worlds: the floor-plan state, the kinematic twin, the top-down pymunk world, the roadmap."""
