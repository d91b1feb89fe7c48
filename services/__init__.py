"""The stack's services, each a package runnable as `python -m services.<name>`."""
import os

# numpy's OpenBLAS gives a process a helper thread per core for its larger products (the
# --fleet policy's batches), and the helpers spin between calls: a 45-scan batch took the
# same 44 ms with them and without, and twice the CPU (docs/performance.md, "BLAS threads").
# A service is one of several processes sharing the cores, so one thread, unless the
# environment says otherwise. Set here because it counts only before numpy loads.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
