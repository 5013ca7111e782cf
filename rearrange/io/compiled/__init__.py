"""Schema checks compiled ahead of time, one module per schema: see
:mod:`rearrange.io.compile_schemas`, which writes them."""
