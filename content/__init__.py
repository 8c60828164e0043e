if __name__ != "snhc.content":  # the folder imported by its own name would be a second copy of it
    raise ImportError(f"{__name__}: this folder is the subpackage snhc.content; import that")
