"""The mission's behaviours: one module per decision, the blackboard contract, the filters."""
