"""cara's version (kept equal to ``pyproject.toml``'s); ``cara.__version__`` re-exports it, and
modules that ``cara`` itself imports (the pipeline) read it here, which keeps ``cara`` out of
their imports."""

__version__ = "0.1.0"
