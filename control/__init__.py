"""Online whole-body control: tasks, contacts, formulations, solvers and the three controllers."""
