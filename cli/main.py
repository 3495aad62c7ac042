"""Entry point placeholder; the commands are being built."""

def main() -> None:
    raise SystemExit("stringsplice: command line not built yet")
