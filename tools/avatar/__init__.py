"""The project's own default avatar, authored as code: `skeleton` (the H-Anim default joint
centres), `surfaces` (lofts, capsules, ellipsoids), `figure` (the segments and their
materials), `vrml` (the H-Anim 1.1 VRML 2.0 text). `tools/make_avatar.py` runs it."""
