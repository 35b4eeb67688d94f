"""The SynthTown study, built on asyncdepth_plugin: world generation to results tables,
test-time ablations, benchmarks and the study's figures. The library never imports it."""
