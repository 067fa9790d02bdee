"""Whole-body QP controller of paper sec. IV: state, tasks, constraints, QP, per-phase controllers."""
