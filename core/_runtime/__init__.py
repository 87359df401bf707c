"""The machinery under the paper's stages, private to the core: threads and worker processes
for the sweeps (:mod:`.threads`, :mod:`.workers`, :mod:`.shared`), chunked whole-grid
reductions (:mod:`.chunked`) and the allocator switches (:mod:`.memory`).

Nothing here changes a value computed: results are the same, bit for bit, for any thread or
process count and with every switch on or off (the tests in tests/core check it).
"""
