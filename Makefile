# psph developer entry points. Every target sets up the environment first
# (scripts/bootstrap.sh is idempotent: a second call returns at once).
VENV ?= .venv
PY := $(VENV)/bin/python

.PHONY: env test test-serial test-mpi check-configs clean

env:
	bash scripts/bootstrap.sh

## the README's test command: serial tests, then the MPI tests under mpirun -n 2
test: env
	bash scripts/run-tests.sh

test-serial: env
	bash scripts/run-tests.sh serial

test-mpi: env
	bash scripts/run-tests.sh mpi

check-configs: env
	for f in configs/*.yaml; do $(PY) -m psph check --quiet $$f || exit 1; done

clean:
	rm -rf runs .pytest_cache
