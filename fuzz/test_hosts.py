#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Host programs never see a crash or an escaped C++ exception on a corrupt file: stock `oiiotool --info`
with ptmkit's plugin (OIIO_LIBRARY_PATH), OpenImageIO's Python binding through the same plugin, and the
ptmkit Python module (ptmkit.readPTM on .ptm/.rti, ptmkit.readLightPositions on .lp) each read every file
of the corpus, and each must either succeed or report a clean error: oiiotool exits 0 or 1 with a message,
the Python calls return or raise a Python exception; a signal (a crash, std::terminate's abort) or an
exit other than the script's own is a failure naming the file.

The corpus: the fuzzers' committed reproducers (fuzz/corpus/), what a fuzz run collected
($PTMKIT_FUZZ_CORPUS: folders separated by ':', e.g. build/fuzz/corpus after fuzz/run), and deterministic
corruptions (truncations, header edits, byte flips) of the real files ($PTMKIT_TEST_DATA) and of
PTMs/.lp files written here. Exits 77 (CTest: skipped) when a host is missing.
"""
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.environ.get("PTMKIT_TEST_DATA", os.path.join(HERE, "..", "..", "shared", "data"))
PLUGIN_DIR = os.environ.get("OIIO_LIBRARY_PATH", "")
OIIOTOOL = shutil.which("oiiotool")
EXTENSIONS = (".ptm", ".rti", ".lp")


def corruptions(name, data, rng, count):
    """Deterministic damaged copies of `data`: truncations, header lines edited, bytes flipped."""
    out = []
    for frac in (0.0, 0.01, 0.05, 0.2, 0.5, 0.9, 0.999):
        out.append(("%s.trunc%g" % (name, frac), data[: int(len(data) * frac)]))
    head_end = min(len(data), 400)
    lines = data[:head_end].split(b"\n")
    for i in range(min(len(lines) - 1, 6)):
        for repl in (b"", b"-1", b"0", b"99999999", b"nan", b"1e39", b"4294967295", b"x" * 300):
            edited = b"\n".join(lines[:i] + [repl] + lines[i + 1:]) + data[head_end:]
            out.append(("%s.line%d_%s" % (name, i, repl[:8].decode()), edited))
    for k in range(count):
        b = bytearray(data)
        for _ in range(rng.randint(1, 8)):
            pos = rng.randrange(len(b)) if rng.random() < 0.5 or len(b) <= head_end else rng.randrange(head_end)
            b[pos] = rng.randrange(256)
        out.append(("%s.flip%d" % (name, k), bytes(b)))
    return out


def build_corpus(folder):
    rng = random.Random(25)
    sources = []
    for rel in ("ptm/tablet1.ptm", "rti/vase.rti"):
        p = os.path.join(DATA, rel)
        if os.path.exists(p):
            with open(p, "rb") as f:
                sources.append((os.path.basename(p), f.read()))
    import ptmkit
    import numpy as np
    for channels in (9, 18):
        coeffs = (np.arange(6 * 8 * channels, dtype=np.float32).reshape(6, 8, channels) % 7) / 7.0
        p = os.path.join(folder, "made%d.ptm" % channels)
        ptmkit.writePTM(p, coeffs)
        with open(p, "rb") as f:
            sources.append((os.path.basename(p), f.read()))
        os.remove(p)
    sources.append(("made.lp", b"3\nIMG_1.JPG 0.1 0.2 0.97\nIMG 2.jpg\t0,5 0,1 0,86\r\nIMG_3.JPG 0 0 1\n"))
    files = []
    for name, data in sources:
        stem, ext = os.path.splitext(name)
        for cname, cdata in corruptions(stem, data, rng, 12):
            files.append((cname + ext, cdata))
    committed = os.path.join(HERE, "corpus")
    for root in [committed] + [d for d in os.environ.get("PTMKIT_FUZZ_CORPUS", "").split(":") if d]:
        prefix = "repro_" if root == committed else ""
        for dirpath, _, names in os.walk(root):
            target = os.path.basename(dirpath)
            ext = {"fuzz_read_ptm": ".ptm", "fuzz_read_rti": ".rti", "fuzz_parse_lp": ".lp"}.get(target)
            for n in sorted(names) if ext else []:
                with open(os.path.join(dirpath, n), "rb") as f:
                    files.append(("%s%s_%s%s" % (prefix, target, n[:16], ext), f.read()))
    paths = []
    for i, (name, data) in enumerate(files):
        p = os.path.join(folder, "%05d_%s" % (i, name.replace(os.sep, "_")))
        with open(p, "wb") as f:
            f.write(data)
        paths.append(p)
    return paths


# Run in a child interpreter so a crash is seen as its exit: reads each file named on stdin, prints
# "ok PATH" / "error PATH" before moving on, so the last line names the file a crash happened on.
PYTHON_HOST = r"""
import sys
host = sys.argv[1]
if host == "oiio":
    import OpenImageIO as oiio
else:
    import ptmkit
for line in sys.stdin:
    path = line.rstrip("\n")
    print("start " + path, flush=True)
    try:
        if host == "oiio":
            buf = oiio.ImageBuf(path)
            if not (buf.read(0, 0, True) and buf.get_pixels(oiio.FLOAT) is not None):
                message = buf.geterror() or oiio.geterror()
                print(("error %s OIIO" if message else "silent %s") % path, flush=True)
                continue
        elif path.endswith(".lp"):
            ptmkit.readLightPositions(path)
        else:
            ptmkit.readPTM(path)
        print("ok " + path, flush=True)
    except Exception as e:  # a clean error: the host's own exception type
        print("error %s %s" % (path, type(e).__name__), flush=True)
print("done", flush=True)
"""


class Hosts(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="ptmkit-hosts-")
        cls.paths = build_corpus(cls.tmp)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def python_host(self, host, paths):
        r = subprocess.run([sys.executable, "-c", PYTHON_HOST, host], input="\n".join(paths) + "\n",
                           capture_output=True, text=True, timeout=1200)
        lines = r.stdout.splitlines()
        last = [l for l in lines if l.startswith("start ")]
        self.assertEqual(r.returncode, 0, "%s host died (exit %d) on %s\n%s" %
                         (host, r.returncode, last[-1][6:] if last else "?", r.stderr[-2000:]))
        self.assertEqual(lines[-1], "done")
        self.assertEqual([l for l in lines if l.startswith("silent ")], [], "failed without a message")
        results = [l.split()[0] for l in lines if l.split()[0] in ("ok", "error")]
        self.assertEqual(len(results), len(paths))
        return results

    def test_ptmkit_python_module(self):
        results = self.python_host("ptmkit", self.paths)
        print("ptmkit module: %d files, %d read, %d clean errors" % (len(results), results.count("ok"), results.count("error")))
        self.assertGreater(results.count("error"), len(results) // 4)  # the corpus is mostly corrupt

    def test_oiio_python_binding(self):
        paths = [p for p in self.paths if not p.endswith(".lp")]
        results = self.python_host("oiio", paths)
        print("OIIO Python: %d files, %d read, %d clean errors" % (len(results), results.count("ok"), results.count("error")))

    def test_oiiotool_info(self):
        # One oiiotool process per file (it stops at a command line's first bad input): every
        # committed reproducer and an even sample of the rest, ~150 runs.
        paths = [p for p in self.paths if not p.endswith(".lp")]
        paths = [p for i, p in enumerate(paths) if "_repro_" in p or i % max(1, len(paths) // 60) == 0]
        errors = 0
        for p in paths:
            r = subprocess.run([OIIOTOOL, "--info", "-v", p], capture_output=True, text=True, timeout=120)
            self.assertIn(r.returncode, (0, 1), "oiiotool --info %s: exit %d\n%s" % (p, r.returncode, r.stderr[-2000:]))
            if r.returncode:
                errors += 1
                self.assertIn("error", (r.stdout + r.stderr).lower(), "oiiotool failed without a message on %s" % p)
        print("oiiotool --info: %d files, %d clean errors" % (len(paths), errors))


if __name__ == "__main__":
    missing = []
    if not OIIOTOOL:
        missing.append("oiiotool (openimageio-tools)")
    if not PLUGIN_DIR:
        missing.append("OIIO_LIBRARY_PATH (the plugin's folder)")
    for module in ("OpenImageIO", "ptmkit", "numpy"):
        try:
            __import__(module)
        except ImportError:
            missing.append("Python module " + module)
    if missing:
        print("test_hosts: skipped, missing: " + ", ".join(missing))
        sys.exit(77)
    unittest.main(verbosity=2)
