#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Black-box tests of ptm.imageio.so with Debian's stock OpenImageIO tools, in the style of
OpenImageIO's own testsuite: run iinfo / oiiotool / iconvert / idiff, compare text output with a
committed reference and images with idiff. One CTest test per case:

    runtest.py <case> --testtool PATH --plugin-dir DIR --ref-dir DIR --work DIR [--data DIR] [--python PATH]

Exit codes: 0 pass, 1 fail, 77 skipped (missing real data or tool), as CTest's SKIP_RETURN_CODE.
Set PTMKIT_UPDATE_REFERENCE=1 to rewrite the reference texts instead of comparing (then review
the diff before committing).
"""
import argparse
import math
import os
import shutil
import subprocess
import sys

SKIP = 77
TIMEOUT = 60  # seconds per tool run: a hang is a failure


class Failure(Exception):
    pass


class Skip(Exception):
    pass


class Suite:
    def __init__(self, args):
        self.args = args
        self.work = os.path.abspath(args.work)
        shutil.rmtree(self.work, ignore_errors=True)
        os.makedirs(self.work)
        self.env = dict(os.environ, OIIO_LIBRARY_PATH=os.path.abspath(args.plugin_dir))
        self.fixtures = os.path.join(self.work, "fixtures")
        self.run([args.testtool, "fixtures", self.fixtures])

    # --- running tools -------------------------------------------------------------------
    def run(self, cmd, expect_ok=True, env=None, cwd=None):
        """Runs cmd; returns (returncode, stdout + stderr). expect_ok True/False checks the exit code
        (None: either). A signal (crash) or a hang always fails."""
        try:
            p = subprocess.run(cmd, cwd=cwd or self.work, env=env or self.env, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            raise Failure("hung (> %d s): %s" % (TIMEOUT, " ".join(cmd)))
        out = p.stdout.decode("utf-8", "replace")
        if p.returncode < 0:
            raise Failure("killed by signal %d: %s\n%s" % (-p.returncode, " ".join(cmd), out))
        if expect_ok is True and p.returncode != 0:
            raise Failure("exit code %d: %s\n%s" % (p.returncode, " ".join(cmd), out))
        if expect_ok is False and p.returncode == 0:
            raise Failure("expected a failure, got success: %s\n%s" % (" ".join(cmd), out))
        return p.returncode, out

    def fixture(self, name):
        return os.path.join(self.fixtures, name)

    def data(self, relative):
        root = os.environ.get("PTMKIT_TEST_DATA") or self.args.data or ""
        path = os.path.join(root, relative)
        if not root or not os.path.exists(path):
            message = "real test data '%s' not found: set PTMKIT_TEST_DATA to the shared data folder" % relative
            # CI sets PTMKIT_REQUIRE_DATA=1: missing data is then a failure, not a skip.
            raise (Failure if os.environ.get("PTMKIT_REQUIRE_DATA") == "1" else Skip)(message)
        return path

    def out(self, name):
        return os.path.join(self.work, name)

    # --- checks ----------------------------------------------------------------------------
    def refs(self, jobs):
        """The core's relighting of each (input, light, mode, output), in one testtool run."""
        self.run([self.args.testtool, "relight"] + [x for job in jobs for x in job])

    def diff(self, pairs):
        """Compares image pairs in ONE oiiotool run (a process start costs ~0.5 s of CPU):
        each pair is (a, b) for exact equality or (a, b, tolerance) / (a, b, tolerance, percent).
        An input may be a list: its hints and the name (oiiotool's --iconfig applies to the next
        input only), e.g. ["--iconfig", "ptm:light", "0.5,0.3", "x.ptm"]."""
        cmd = ["oiiotool"]
        for pair in pairs:
            a, b = pair[0], pair[1]
            tol = pair[2] if len(pair) > 2 else 1e-6
            pct = pair[3] if len(pair) > 3 else 0
            cmd += ["--fail", str(tol), "--warn", str(tol), "--failpercent", str(pct), "--warnpercent", str(pct)]
            for image in (a, b):
                cmd += list(image) if isinstance(image, (list, tuple)) else [image]
            cmd += ["--diff"]
        _, out = self.run(cmd, expect_ok=None)
        blocks = out.split("Computing diff of ")[1:]
        if len(blocks) != len(pairs):
            raise Failure("oiiotool compared %d pairs, expected %d:\n%s" % (len(blocks), len(pairs), out))
        for pair, block in zip(pairs, blocks):
            if "PASS" not in block:
                raise Failure("images differ: %s vs %s\n%s" % (pair[0], pair[1], block))

    def idiff(self, a, b, fail=None):
        """The idiff tool itself: exact, or within `fail`."""
        tol = [] if fail is None else ["-fail", str(fail), "-warn", str(fail)]
        _, out = self.run(["idiff"] + tol + [a, b], expect_ok=None)
        if "PASS" not in out:
            raise Failure("idiff %s %s did not pass:\n%s" % (a, b, out))

    def differ(self, a, b):
        _, out = self.run(["idiff", a, b], expect_ok=None)
        if "FAILURE" not in out:
            raise Failure("expected %s and %s to differ:\n%s" % (a, b, out))

    def contains(self, text, *needles):
        for n in needles:
            if n not in text:
                raise Failure("expected %r in:\n%s" % (n, text))

    def reference_text(self, name, text):
        """Compares with ref/<name> (or rewrites it when PTMKIT_UPDATE_REFERENCE=1)."""
        path = os.path.join(self.args.ref_dir, name)
        if os.environ.get("PTMKIT_UPDATE_REFERENCE") == "1":
            with open(path, "w") as f:
                f.write(text)
            print("rewrote", path)
            return
        with open(path) as f:
            expected = f.read()
        if text != expected:
            got = self.out(name + ".out")
            with open(got, "w") as f:
                f.write(text)
            raise Failure("output differs from %s (got %s); `diff %s %s`" % (path, got, path, got))


# --- the cases ------------------------------------------------------------------------------
GOOD = ["lrgb.ptm", "rgb.ptm", "jpeg.ptm", "v11.ptm", "hsh.rti"]
BAD = {  # fixture -> what the message must say
    "empty.ptm": "empty",
    "truncated.ptm": "truncated",
    "badversion.ptm": "PTM_9.9",
    "jpegls.ptm": "JPEG-LS",
    "huge.ptm": "60000x60000",
    "badjpeg.ptm": "JPEG",
    "truncated.rti": "truncated",
    "text.ptm": "text.ptm",
}
COEFF_NAMES = {"lrgb": "a0,a1,a2,a3,a4,a5,R,G,B",
               "rgb": ",".join(c + ".a" + str(i) for c in "RGB" for i in range(6))}


def case_info(s):
    """oiiotool --info -v -a --hash on every fixture, plain and with options: the reference text."""
    names = GOOD + ["lrgb.ptm?output=coefficients", "rgb.ptm?output=coefficients", "hsh.rti?output=coefficients",
                    "lrgb.ptm?light=0.5,0.3&mode=diffuse-gain&gain=3", "rgb.ptm?type=float",
                    "lrgb.ptm?light=-0.4,0.2,0.9&mode=specular&exponent=20", "lrgb.ptm?mode=normals&type=float"]
    _, out = s.run(["oiiotool", "--info", "-v", "-a", "--hash"] + names, cwd=s.fixtures)
    s.reference_text("info.txt", out)
    # The module is what reads them: without OIIO_LIBRARY_PATH the stock tools cannot.
    env = dict(os.environ)
    env.pop("OIIO_LIBRARY_PATH", None)
    s.run(["iinfo", s.fixture("lrgb.ptm")], expect_ok=False, env=env)


def case_relight(s):
    """Relighting through the tools equals the core's, byte for byte: every kind and mode."""
    f = s.fixture
    jobs = [(f("lrgb.ptm"), "0.5,0.3", "default", s.out("lrgb.png")),
            (f("lrgb.ptm"), "-0.6,0.1,0.4", "default", s.out("lrgb-b.png")),
            (f("rgb.ptm"), "0.2,-0.4", "default", s.out("rgb.png")),
            (f("jpeg.ptm"), "0.3,0.3", "default", s.out("jpeg.png")),
            (f("v11.ptm"), "0,0.5", "default", s.out("v11.png")),
            (f("hsh.rti"), "0.4,0.2", "default", s.out("rti.png")),
            (f("lrgb.ptm"), "0.5,0.3", "diffuse-gain", s.out("gain.png")),
            (f("lrgb.ptm"), "0.5,0.3", "specular", s.out("specular.png")),
            (f("rgb.ptm"), "0.5,0.3", "normals", s.out("normals.png")),
            (f("rgb.ptm"), "0.1,0.7", "default", s.out("float.exr"))]
    s.refs(jobs)
    # Configuration hints (oiiotool --iconfig), written to a file and compared with the idiff tool.
    ours = s.out("lrgb-config.png")
    s.run(["oiiotool", "--iconfig", "ptm:light", "0.5,0.3", f("lrgb.ptm"), "-o", ours])
    s.idiff(ours, s.out("lrgb.png"))
    s.differ(ours, s.out("lrgb-b.png"))  # the light matters
    # The rest in one oiiotool run: the query form of every job.
    pairs = []
    for src, light, mode, ref in jobs:
        query = "%s?light=%s&mode=%s" % (src, light, mode) + ("&type=float" if ref.endswith(".exr") else "")
        pairs.append((query, ref))
    s.diff(pairs)
    # Bad options are errors naming the option.
    _, out = s.run(["iinfo", f("lrgb.ptm") + "?mode=glossy", f("lrgb.ptm") + "?light=2,2"], expect_ok=False)
    s.contains(out, "ptm:mode", "glossy", "ptm:light", "unit disc")


def case_tablet(s):
    """The real HP tablet (and the real HSH vase): iinfo -v; oiiotool relighting equals the core's."""
    tablet, vase = s.data("ptm/tablet1.ptm"), s.data("rti/vase.rti")
    _, out = s.run(["iinfo", "-v", tablet, vase])
    s.contains(out, "512 x  512, 3 channel, uint8 ptm", 'ptm:format: "PTM_FORMAT_JPEG_LRGB"', "ptm:jpegquality: 95",
               'ptm:version: "PTM_1.2"', "ptm:light: 0, 0, 1",
               "320 x  470, 3 channel, uint8 ptm", 'ptm:format: "RTI_HSH"', "rti:terms: 9")
    relit = s.out("relit.png")
    s.refs([(tablet, "0.5,0.3", "default", s.out("tablet-ref.png")),
            (tablet, "-0.3,0.6", "specular", s.out("tablet-specular-ref.png")),
            (vase, "0.5,0.3", "default", s.out("vase-ref.png"))])
    s.run(["oiiotool", "--iconfig", "ptm:light", "0.5,0.3", tablet, "-o", relit])
    s.diff([(relit, s.out("tablet-ref.png")),
            (tablet + "?light=-0.3,0.6&mode=specular", s.out("tablet-specular-ref.png")),
            (vase + "?light=0.5,0.3", s.out("vase-ref.png"))])


def case_query(s):
    """Options in the file name, the only way for iinfo, idiff, iv and maketx."""
    src = s.fixture("lrgb.ptm")
    query = src + "?light=0.5,0.3,0.8&mode=specular&kd=0.5"
    _, out = s.run(["iinfo", "-v", query, src + "?colour=red"], expect_ok=False)
    s.contains(out, 'ptm:mode: "specular"', "ptm:kd: 0.5", "ptm:light: 0.505076, 0.303046, 0.808122",
               "ptm:colour", "unknown option")
    by_config = s.out("config.png")
    s.run(["oiiotool", "--iconfig", "ptm:light", "0.5,0.3,0.8", "--iconfig", "ptm:mode", "specular",
           "--iconfig", "ptm:kd", "0.5", src, "-o", by_config])
    s.idiff(query, by_config)  # idiff reads the query name itself
    # A query overrides a configuration hint.
    s.diff([(query, by_config), (["--iconfig", "ptm:light", "-1,0,0.1", query], by_config)])


def case_coefficients(s):
    """ptm:output=coefficients: 9 / 18 float channels in core units, equal to the core's planes."""
    outs = []
    cmd = ["oiiotool"]
    for name in ["lrgb.ptm", "rgb.ptm", "jpeg.ptm"]:
        cmd += ["--iconfig", "ptm:output", "coefficients", s.fixture(name), "-o", s.out(name + ".exr")]
        outs.append((s.fixture(name), s.out(name + ".exr"), s.out(name + "-ref.exr")))
    s.run(cmd)
    s.run([s.args.testtool, "coeffs"] + [x for src, _, ref in outs for x in (src, ref)])
    _, out = s.run(["iinfo", "-v", outs[0][1], outs[1][1]])
    s.contains(out, "9 channel, float openexr", "18 channel, float openexr", "a5", "G.a3")
    # EXR keeps channels sorted by name: --ch puts the reference back in plane order.
    kinds = ["lrgb", "rgb", "lrgb"]
    s.diff([(ours, ref) for _, ours, ref in outs] +
           [(src + "?output=coefficients", [ref, "--ch", COEFF_NAMES[k]]) for (src, _, ref), k in zip(outs, kinds)])


def case_roundtrip(s):
    """PTM -> coefficients -> PTM and HSH .rti -> coefficients -> .rti through oiiotool and iconvert
    (via EXR), checked with idiff."""
    f = s.fixture
    # Requantisation moves a coefficient by at most half a step of the new scale (< 0.01 here)
    # and a relit pixel by a level or two.
    coeff_tol, relit_tol = 0.01, 2.5 / 255
    cmd = ["oiiotool"]
    coeffs = ["--iconfig", "ptm:output", "coefficients"]  # --iconfig applies to the next input only
    pairs = []
    for name in ["lrgb.ptm", "rgb.ptm", "jpeg.ptm", "v11.ptm"]:
        back = s.out("back-" + name)
        cmd += coeffs + [f(name), "-o", back]
        pairs += [(back + "?output=coefficients", f(name) + "?output=coefficients", coeff_tol),
                  (back + "?light=0.6,-0.5", f(name) + "?light=0.6,-0.5", relit_tol)]
    jpeg = s.out("jpeg95.ptm")
    cmd += coeffs + [f("lrgb.ptm"), "--compression", "jpeg:95", "-o", jpeg]  # compression=jpeg:q writes JPEG_LRGB
    s.run(cmd)
    pairs.append((jpeg, f("lrgb.ptm"), 8 / 255, 1))
    # iconvert takes options from the name only: PTM -> EXR -> PTM. (EXR sorts channels by name;
    # the writer matches them by name, and --ch puts them back in plane order for the diff.)
    exr, back = s.out("coeffs.exr"), s.out("iconvert.ptm")
    s.run(["iconvert", f("rgb.ptm") + "?output=coefficients", exr])
    s.run(["iconvert", exr, back])
    s.idiff(back, f("rgb.ptm"), fail=relit_tol)
    s.diff(pairs)
    s.run(["oiiotool", "--fail", str(coeff_tol), back + "?output=coefficients", exr, "--ch", COEFF_NAMES["rgb"],
           "--diff"])
    _, out = s.run(["iinfo", "-v", back, jpeg, f("lrgb.ptm")])
    s.contains(out, 'ptm:format: "PTM_FORMAT_RGB"', 'ptm:format: "PTM_FORMAT_JPEG_LRGB"', "ptm:jpegquality: 95")
    # HSH: .rti -> coefficients -> .rti with oiiotool, and through EXR with iconvert (EXR sorts the
    # channels by name; the writer matches R.h0..B.h8 by name).
    hsh, hsh_back, hsh_exr, hsh_iconv = f("hsh.rti"), s.out("back-hsh.rti"), s.out("hsh.exr"), s.out("iconvert.rti")
    s.run(["oiiotool", "--iconfig", "ptm:output", "coefficients", hsh, "-o", hsh_back])
    s.run(["iconvert", hsh + "?output=coefficients", hsh_exr])
    s.run(["iconvert", hsh_exr, hsh_iconv])
    s.diff([(hsh_back + "?output=coefficients", hsh + "?output=coefficients", coeff_tol),
            (hsh_back + "?light=0.6,-0.5", hsh + "?light=0.6,-0.5", relit_tol),
            (hsh_iconv + "?light=0.6,-0.5&mode=specular", hsh + "?light=0.6,-0.5&mode=specular", relit_tol)])
    _, out = s.run(["iinfo", "-v", hsh_back, hsh_iconv])
    if out.count('ptm:format: "RTI_HSH"') != 2:
        raise Failure("the written .rti files are not read as HSH:\n" + out)
    # A relit RGB image is not a PTM: a clear error, and no file is left behind. --iconfig applies
    # to the inputs that follow it (oiiotool's rule): after the input it is too late.
    flat = s.out("flat.ptm")
    _, out = s.run(["oiiotool", f("lrgb.ptm"), "--iconfig", "ptm:output", "coefficients", "-o", flat],
                   expect_ok=False)
    s.contains(out, "coefficient image", "--iconfig ptm:output coefficients")
    if os.path.exists(flat):
        raise Failure("a rejected write left %s behind" % flat)


def case_roundtrip_tablet(s):
    """The real tablet through oiiotool's coefficient round trip, raw and JPEG."""
    tablet = s.data("ptm/tablet1.ptm")
    raw, jpeg = s.out("tablet-raw.ptm"), s.out("tablet-jpeg.ptm")
    s.run(["oiiotool", "--iconfig", "ptm:output", "coefficients", tablet, "-o", raw,
           "--iconfig", "ptm:output", "coefficients", tablet, "--compression", "jpeg:95", "-o", jpeg])
    s.diff([(raw + "?output=coefficients", tablet + "?output=coefficients", 0.01),
            (raw + "?light=0.5,0.3", tablet + "?light=0.5,0.3", 2.5 / 255),
            (jpeg + "?light=0.5,0.3", tablet + "?light=0.5,0.3", 10 / 255, 2)])


def check_bad_output(s, out, names):
    for name in names:
        line = [l for l in out.splitlines() if name in l]
        if not line:
            raise Failure("no message names %s:\n%s" % (name, out))
        if BAD[name] not in "\n".join(line):
            raise Failure("the message about %s does not say %r:\n%s" % (name, BAD[name], "\n".join(line)))


def case_corrupt(s):
    """Damaged files: the tools report an error naming the file and the problem; no crash, no hang."""
    bad = sorted(BAD)
    _, out = s.run(["iinfo", "-v"] + [s.fixture(n) for n in bad], expect_ok=False)
    check_bad_output(s, out, bad)
    for name, cmd in [("truncated.ptm", ["oiiotool", s.fixture("truncated.ptm"), "-o", s.out("x.png")]),
                      ("badjpeg.ptm", ["iconvert", s.fixture("badjpeg.ptm"), s.out("x.tif")]),
                      ("huge.ptm", ["idiff", s.fixture("huge.ptm"), s.fixture("lrgb.ptm")])]:
        _, out = s.run(cmd, expect_ok=False)
        check_bad_output(s, out, [name])
    for leftover in ("x.png", "x.tif"):
        if os.path.exists(s.out(leftover)):
            raise Failure("%s was written from a damaged file" % leftover)


def case_corrupt_all_tools(s):
    """Every damaged fixture through every tool (long: 32 tool runs)."""
    for name in sorted(BAD):
        f = s.fixture(name)
        for cmd in (["iinfo", "-v", f], ["oiiotool", f, "-o", s.out("x.png")], ["iconvert", f, s.out("x.tif")],
                    ["idiff", f, s.fixture("lrgb.ptm")]):
            _, out = s.run(cmd, expect_ok=False)
            check_bad_output(s, out, [name])


def case_python(s):
    """The Python binding reads a PTM with a configuration (no numpy needed: ImageBuf.getpixel)."""
    if not s.args.python:
        raise Skip("no python3 with the OpenImageIO module (python3-openimageio) was found")
    ref = s.out("py-ref.png")
    s.refs([(s.fixture("lrgb.ptm"), "0.5,0.3", "default", ref)])
    script = r"""
import sys
import OpenImageIO as oiio
src, ref = sys.argv[1], sys.argv[2]
config = oiio.ImageSpec()
config.attribute("ptm:light", "0.5,0.3")
inp = oiio.ImageInput.open(src, config)
assert inp, oiio.geterror()
spec = inp.spec()
assert (spec.width, spec.height, spec.nchannels) == (24, 16, 3), (spec.width, spec.height, spec.nchannels)
light = spec.getattribute("ptm:light")
assert abs(light[0] - 0.5) < 1e-6 and abs(light[1] - 0.3) < 1e-6, light
assert spec.getattribute("ptm:format") == "PTM_FORMAT_LRGB"
inp.close()
buf, want = oiio.ImageBuf(src, 0, 0, config), oiio.ImageBuf(ref)
for y in range(spec.height):
    for x in range(spec.width):
        assert buf.getpixel(x, y) == want.getpixel(x, y), (x, y, buf.getpixel(x, y), want.getpixel(x, y))
# A float[3] light works as well as a string.
config = oiio.ImageSpec()
config.attribute("ptm:light", "float[3]", (0.5, 0.3, 0.8))
config.attribute("ptm:output", "coefficients")
coeffs = oiio.ImageBuf(src, 0, 0, config)
assert coeffs.spec().nchannels == 9 and coeffs.spec().channelnames[0] == "a0", coeffs.spec().channelnames
bad = oiio.ImageInput.open(src + "?mode=nope")
assert bad is None and "ptm:mode" in oiio.geterror()
print("python ok")
"""
    _, out = s.run([s.args.python, "-c", script, s.fixture("lrgb.ptm"), ref])
    s.contains(out, "python ok")


CASES = {name[5:]: fn for name, fn in globals().items() if name.startswith("case_")}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", choices=sorted(CASES))
    p.add_argument("--testtool", required=True)
    p.add_argument("--plugin-dir", required=True)
    p.add_argument("--ref-dir", required=True)
    p.add_argument("--work", required=True)
    p.add_argument("--data", default="")
    p.add_argument("--python", default="")
    args = p.parse_args()
    for tool in ("iinfo", "oiiotool", "iconvert", "idiff"):
        if not shutil.which(tool):
            print("SKIP: %s not found (Debian: openimageio-tools)" % tool)
            return SKIP
    try:
        CASES[args.case](Suite(args))
    except Skip as e:
        print("SKIP:", e)
        return SKIP
    except Failure as e:
        print("FAIL:", e)
        return 1
    print("PASS:", args.case)
    return 0


if __name__ == "__main__":
    sys.exit(main())
