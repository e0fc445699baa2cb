# Cross-component tests: integration (multi-process over DDS), scenarios, replay and benchmarks.
# Unit tests of a core live beside the core in components/<name>/test.
ascento_add_children()
