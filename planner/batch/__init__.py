"""Batch planning on a Dask cluster: many specifications, or one large plan, in chunks
across workers (``runner``); the problem travels as bytes (``payload``), results land in
an output folder with an ``index.json`` (``index``) and are reused while their inputs
(``inputs``) are unchanged.  Only ``cluster`` imports Dask."""
