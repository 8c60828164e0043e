"""Camera/video head tracker: background model → person region → moments → head BAPs, or
facial landmarks → head BAPs (the face method, tracker.face).

Importing the package imports nothing heavy; torch comes with `tracker.pipeline` and the
modules it uses. `tracker.live.TrackerSource` (the `snhc.sources` plugin) imports torch only
in its tracking thread. See docs/tracker.md.
"""

if __name__ != "snhc.tracker":  # the folder imported by its own name would be a second copy of it
    raise ImportError(f"{__name__}: this folder is the subpackage snhc.tracker; import that")
