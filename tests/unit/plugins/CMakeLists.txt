# Tests of plugins/: tests/unit/plugins/<name> mirrors plugins/<name>.
add_subdirectory(support)
