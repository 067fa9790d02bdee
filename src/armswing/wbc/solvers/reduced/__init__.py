"""The compiled QP core's parts, by concept (:mod:`armswing.wbc.solvers.reduced_qp` joins
them into one control tick): :mod:`~armswing.wbc.solvers.reduced.assembly` (the QP's
structures and its Hessian and rows), :mod:`~armswing.wbc.solvers.reduced.elimination`
(the equalities removed by variable reduction, a reduced solution expanded) and
:mod:`~armswing.wbc.solvers.reduced.active_set` (the KKT check of a guessed active set).
"""
