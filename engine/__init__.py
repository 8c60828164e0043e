if __name__ != "snhc.engine":  # the folder imported by its own name would be a second copy of it
    raise ImportError(f"{__name__}: this folder is the subpackage snhc.engine; import that")
