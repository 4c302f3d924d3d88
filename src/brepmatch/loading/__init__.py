"""Loading: safe reading of CAD files and the entity graph (``brepmatch.loading.part.load``)."""
