"""The transient engine: a scheme (init/predict/residual/tangent/correct), Newton's method on
each step, a step controller, an output policy and typed statistics, wired together by
:func:`~bhadyn.solve.transient.engine.simulate`."""
