"""A local worker process: ``python -m coilspring.study.worker READ_FD WRITE_FD MODULE:FUNCTION``.

Started by local_pool.py with its own pipes (not stdin/stdout, so prints cannot corrupt them) and
one BLAS/OpenMP thread in its environment. It imports what a variant needs first (so that the first
variant's time is its own, and the imports overlap the parent's set-up), then runs one task at a time: receives a task dict, answers ("started", hash, pid) and then
("done", hash, record); None stops it.
"""
import os
import signal
import sys
from importlib import import_module
from multiprocessing.connection import Connection


def main(argv):
    read_fd, write_fd, target = int(argv[0]), int(argv[1]), argv[2]
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the parent's to handle
    from coilspring.study.evaluate import warm_up

    warm_up()
    module, _, name = target.partition(":")
    evaluate = getattr(import_module(module), name)
    tasks, results = Connection(read_fd, writable=False), Connection(write_fd, readable=False)
    while True:
        try:
            task = tasks.recv()
        except EOFError:
            break
        if task is None:
            break
        results.send(("started", task["hash"], os.getpid()))
        results.send(("done", task["hash"], evaluate(task)))
    # Everything this process made has been sent: leave without the interpreter's teardown
    # (freeing every module and C++ object takes a second, on the study's clock).
    results.close()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    main(sys.argv[1:])
