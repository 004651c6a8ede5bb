import sys

try:
    from coilspring.cli import main
except (KeyboardInterrupt, ImportError) as err:
    # Ctrl-C while importing (a C extension's import turns it into ImportError): the same exit
    # code as during work (issue 20).
    if not isinstance(err, KeyboardInterrupt) and not isinstance(err.__cause__ or err.__context__, KeyboardInterrupt):
        raise
    print("coilspring: interrupted", file=sys.stderr)
    sys.exit(130)

sys.exit(main())
