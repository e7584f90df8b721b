"""The browser studio's server: a FastAPI app over the public API and the programs engine."""
