# suites mirror the source folders
