"""``brepmatch serve``: the matcher as a warm HTTP JSON service (FastAPI + uvicorn)."""
