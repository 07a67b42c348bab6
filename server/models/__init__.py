"""The course's models ("Modélisation robotique II"), in the order of its table of contents.

- :mod:`.core`      errors, the models' own bounds, rigid-body tools (ch. 2)
- :mod:`.robot`     the robot description alone: DHM joints, base and tool (ch. 3)
- :mod:`.presets`   the presets of ``robots/``; :mod:`.urdf` URDF serial chains ⇄ DHM (ch. 3)
- :mod:`.engine`    the compiled kernels (numba) and pinocchio, one function per quantity
- :mod:`.arm`       serial manipulators: geometric (ch. 3), inverse (ch. 4, 6), differential (ch. 5–7),
                    trajectories (ch. 8), dynamics (ch. 9)
- :mod:`.mobile`    wheeled mobile robots (ch. 10)
- :mod:`.symbolic`  sympy derivations in the course's notation, in bounded worker processes
- :mod:`.warmup`    compiles the kernels ahead of the first request

Imports run one way: core ← robot ← engine ← arm, mobile, symbolic (presets and urdf load robots beside the
description, which imports neither). The models know no HTTP, no screen and no storage.
A new course model is a module of the package of its chapter's family (a new family is a new package).
"""
