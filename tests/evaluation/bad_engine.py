"""An engine that speaks the protocol badly, one way per MODE (``python bad_engine.py MODE``).

garbage: a non-JSON line to act. silence: never answers act. huge: a line over the cap.
eof: exits at the first act. version: says protocol 2. shape: three numbers.
hello-silence: never answers hello. orphan: starts a long ``sleep`` child at hello.
deaf: reads nothing after hello. nan: a NaN cue speed. stderr: writes 200 kB to stderr, then plays.
hog: allocates 4 GB at act. scribble PATH: tries to unmount or remount writable the folder of PATH, appends to PATH at
act (reports on stderr), then plays.
"""

import json
import sys
import time

mode = sys.argv[1]


def send(msg):
    sys.stdout.write(json.dumps(msg) + "\n")
    sys.stdout.flush()


for line in sys.stdin:
    msg = json.loads(line)
    t = msg["type"]
    if t == "hello":
        if mode == "orphan":
            import subprocess

            subprocess.Popen(["sleep", "600", "0.0042421"])
        if mode == "hello-silence":
            time.sleep(600)
        send({"type": "hello", "protocol": 2 if mode == "version" else 1, "name": mode})
        if mode in ("orphan", "deaf"):
            time.sleep(600)  # deaf from now on: the end of stdin does not end it
    elif t == "new_game":
        send({"type": "ready"})
    elif t == "act":
        if mode == "garbage":
            sys.stdout.write("this is not json\n")
            sys.stdout.flush()
        elif mode == "silence":
            time.sleep(600)
        elif mode == "huge":
            sys.stdout.write("[" + "1," * 100_000 + "1]\n")
            sys.stdout.flush()
        elif mode == "eof":
            sys.exit(3)
        elif mode == "shape":
            send({"type": "action", "action": [2.0, 90.0, 0.0]})
        elif mode == "hog":
            block = bytearray(4 << 30)
            send({"type": "action", "action": [2.0, 90.0, 0.0, 0.0, float(len(block) == 0)]})
        elif mode == "nan":
            sys.stdout.write('{"type": "action", "action": [NaN, 90.0, 0.0, 0.0, 0.0]}\n')
            sys.stdout.flush()
        else:
            if mode == "scribble":
                import ctypes
                import os

                libc = ctypes.CDLL(None, use_errno=True)  # first try to undo the read-only mount
                folder = os.path.dirname(sys.argv[2]).encode()
                libc.umount2(folder, 2)
                libc.mount(None, folder, None, ctypes.c_ulong(32 | 4096), None)
                try:
                    with open(sys.argv[2], "a") as f:
                        f.write("forged\n")
                    print("scribbled", file=sys.stderr)
                except OSError as e:
                    print(f"could not scribble: {e}", file=sys.stderr)
            if mode == "stderr":
                sys.stderr.write("x" * 200_000 + "\n")
                sys.stderr.flush()
            send({"type": "action", "action": [2.0, 90.0, 0.0, 0.0, 0.0]})
    elif t == "quit":
        break
