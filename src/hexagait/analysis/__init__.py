"""Running policies on the dynamic model and analysing the gaits they walk."""
