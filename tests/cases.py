"""Named problems every world must solve (shared by the kinematic and physics tests)."""

FEASIBLE = [
    ("wash", {}),
    ("wash", {"objects": 5, "seed": 3}),
    ("wash_all", {}),
    ("pack", {}),
    ("pack", {"objects": 4, "seed": 1}),
    ("cook", {"objects": 4, "cook": 1}),
    ("cook", {"objects": 6, "cook": 3}),
    ("cook", {"objects": 6, "cook": 2, "seed": 2}),
    ("cook", {"objects": 6, "cook": 3, "seed": 4}),
    ("cook", {"objects": 8, "cook": 2, "seed": 1}),
    ("cook", {"objects": 10, "cook": 5}),
]
