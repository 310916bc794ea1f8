# SPDX-License-Identifier: Apache-2.0
"""OpenCV's own Python generator (modules/python/src2: hdr_parser.py, gen2.py) run on the module's public
headers, and the binding under test (binding.py: ptmkit, or cv2.ptm) compared with what it generates:

- the headers are in forms the generator reads (it runs, every property name is an identifier) and
  every property's type has both converters (pyopencv_to and pyopencv_from) in that OpenCV's
  cv2_convert.cpp/.hpp;
- the binding has exactly the generated functions, classes, properties and constants, every function
  and method with the generated arguments (names, order, which are optional) and prototype line.

So the standalone ptmkit module cannot drift from the cv2.ptm an in-tree OpenCV build makes.

Arguments: the generator folder (gen2.py, hdr_parser.py, cv2_convert.*: scripts/deps puts Debian's
there; $PTMKIT_OPENCV_PYTHON_GENERATOR overrides it) and OpenCV's opencv2/core.hpp (for cv::Algorithm,
Relighter's base). Without the generator the script says so and exits with 77 (CTest: skipped).
"""

import json
import os
import re
import subprocess
import sys
import tempfile
import unittest
import warnings

HERE = os.path.dirname(os.path.abspath(__file__))
INCLUDE = os.path.normpath(os.path.join(HERE, "..", "..", "include"))
GENERATOR = os.environ.get("PTMKIT_OPENCV_PYTHON_GENERATOR") or (sys.argv[1] if len(sys.argv) > 1 else "")
CORE_HPP = sys.argv[2] if len(sys.argv) > 2 else ""

# The Python value type of each C++ property type the module uses.
PYTHON_TYPE = {"int": int, "float": float, "double": float, "bool": bool}


def module_headers():
    top = os.path.join(INCLUDE, "opencv2")
    sub = os.path.join(top, "ptm")
    return [os.path.join(top, "ptm.hpp")] + sorted(os.path.join(sub, f) for f in os.listdir(sub) if f.endswith(".hpp"))


def converter_types(folder):
    """C++ types with both a pyopencv_to and a pyopencv_from specialisation in the generator's sources."""
    text = ""
    for name in ("cv2_convert.cpp", "cv2_convert.hpp", "cv2.cpp"):
        path = os.path.join(folder, name)
        if os.path.exists(path):
            with open(path, encoding="utf-8", errors="replace") as f:
                text += f.read()
    to = set(re.findall(r"bool\s+pyopencv_to\s*\(\s*PyObject\s*\*\s*\w+\s*,\s*([\w:]+)\s*&", text))
    from_ = set(re.findall(r"PyObject\s*\*\s*pyopencv_from\s*\(\s*const\s+([\w:]+)\s*&", text))
    return to & from_


def split_top_level(text):
    """Splits "a: int = 0, b: x.Y = <x.Y(p=1, q=2)>" at the commas outside brackets and quotes."""
    parts, depth, quote, cur = [], 0, None, ""
    for ch in text:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch in "([{<":
            depth += 1
        elif ch in ")]}>":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
            continue
        cur += ch
    if cur.strip():
        parts.append(cur.strip())
    return parts


def gen2_arg_string(required, optional):
    """gen2.py's argument notation: "a, b[, c[, d]]" (FuncVariant.init_pyproto)."""
    s = ", ".join(required)
    s = "[, ".join([s] + optional)
    return s + "]" * len(optional)


def callable_arguments(obj):
    """(arguments in gen2's notation, the docstring's lines) of a binding's function or method.

    cv2's docstrings start with gen2's prototype; pybind11's with its own signature
    "f(a: object, b: int = 0) -> object", whose arguments are translated to gen2's notation.
    """
    lines = [l.strip() for l in (obj.__doc__ or "").splitlines() if l.strip()]
    m = re.match(r"^\w+\((.*)\) -> ", lines[0]) if lines else None
    if not m:
        return None, lines
    args = m.group(1)
    if ": " not in args and not args.startswith("self"):
        return args, lines  # already gen2's notation (cv2)
    required, optional = [], []
    for arg in split_top_level(args):
        name, _, rest = arg.partition(":")
        if name.strip() != "self":
            (optional if "=" in rest else required).append(name.strip())
    return gen2_arg_string(required, optional), lines


class GeneratorRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="ptm-gen2-")
        out = cls.tmp.name
        sources = module_headers()
        if CORE_HPP:
            sources = [CORE_HPP] + sources
        with open(os.path.join(out, "headers.txt"), "w") as f:
            f.write("\n".join(sources) + "\n")
        cls.gen2 = subprocess.run([sys.executable, os.path.join(GENERATOR, "gen2.py"), out, os.path.join(out, "headers.txt")],
                                 cwd=out, capture_output=True, text=True)
        cls.signatures = {}
        path = os.path.join(out, "pyopencv_signatures.json")
        if os.path.exists(path):
            with open(path) as f:
                cls.signatures = json.load(f)
        sys.path.insert(0, GENERATOR)
        with warnings.catch_warnings():  # its regular expressions predate Python 3.6
            warnings.simplefilter("ignore", DeprecationWarning)
            import hdr_parser
        parser = hdr_parser.CppHeaderParser(generate_umat_decls=False, generate_gpumat_decls=False)
        cls.decls = [d for h in module_headers() for d in parser.parse(h)]
        cls.converters = converter_types(GENERATOR)
        from binding import NAME, ptmkit
        cls.binding_name, cls.binding = NAME, ptmkit

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def ptm_entries(self):
        return {k: v for k, v in self.signatures.items() if k.startswith("cv::ptm::")}

    def structs(self):
        """{class name: [(C++ type, property name)]} of the module's CV_EXPORTS_W classes."""
        out = {}
        for d in self.decls:
            if d[0].startswith(("struct cv.ptm.", "class cv.ptm.")):
                out[d[0].split(".")[-1]] = [(p[0], p[1]) for p in d[3]]
        return out

    def test_generator_runs(self):
        self.assertEqual(self.gen2.returncode, 0, self.gen2.stdout + self.gen2.stderr)
        self.assertNotIn("Generator error", self.gen2.stdout + self.gen2.stderr)
        self.assertTrue(self.ptm_entries(), "gen2.py generated nothing for cv::ptm")

    def test_properties_are_readable_and_converted(self):
        structs = self.structs()
        self.assertIn("SynthesisParams", structs)
        self.assertIn("RelightParams", structs)
        self.assertIn("int", self.converters)  # the converter scan found the sources
        for cls, props in structs.items():
            for ctype, name in props:
                self.assertRegex(name, r"^[A-Za-z_]\w*$", "%s: the generator reads property %r (an initialiser "
                                 "in the header?)" % (cls, name))
                self.assertIn(ctype, self.converters, "%s.%s: OpenCV's converters have no %s both ways"
                              % (cls, name, ctype))

    def test_binding_has_every_generated_name_and_no_other(self):
        generated = set()
        for key, variants in self.ptm_entries().items():
            name = variants[0]["name"]  # cv.ptm.relight, cv.ptm.Relighter.relight, cv.ptm.RelightParams
            parts = name.split(".")
            if len(parts) == 3:
                generated.add(parts[2])
        public = {n for n in dir(self.binding) if not n.startswith("_")}
        self.assertEqual(sorted(generated - public), [], "in the generated cv2.ptm, missing from %s" % self.binding_name)
        if self.binding_name == "ptmkit":
            # ptmkit.error stands for cv2.error.
            self.assertEqual(sorted(public - generated - {"error"}), [], "in ptmkit, not in the generated cv2.ptm")

    def test_functions_and_methods_have_the_generated_arguments(self):
        checked = 0
        for key, variants in self.ptm_entries().items():
            v = variants[0]
            if "arg" not in v:
                continue  # a constant or a class
            parts = v["name"].split(".")
            obj = self.binding
            for p in parts[2:]:
                obj = getattr(obj, p)
            prototype = "%s(%s) -> %s" % (parts[-1], v["arg"], v["ret"])
            if parts[-1][0].isupper():
                # A class's constructor: callable with the generated arguments (none here).
                self.assertEqual(v["arg"], "", prototype)
                obj()
                continue
            args, lines = callable_arguments(obj)
            self.assertEqual(args, v["arg"], "%s: arguments differ from the generated %s" % (v["name"], prototype))
            self.assertIn(prototype, lines, "%s: docstring lacks the generated prototype" % v["name"])
            checked += 1
        self.assertGreaterEqual(checked, 10)

    def test_properties_exist_with_their_types(self):
        for cls, props in self.structs().items():
            if not props:
                continue
            instance = getattr(self.binding, cls)()
            public = {n for n in dir(instance) if not n.startswith("_")}
            names = {name for _, name in props}
            self.assertEqual(sorted(names - public), [], "%s.%s: properties missing" % (self.binding_name, cls))
            if self.binding_name == "ptmkit":
                self.assertEqual(sorted(public - names), [], "ptmkit.%s: attributes cv2 would not have" % cls)
            for ctype, name in props:
                self.assertIs(type(getattr(instance, name)), PYTHON_TYPE[ctype], "%s.%s" % (cls, name))

    def test_constants_have_the_generated_values(self):
        values, checked = {}, 0
        for key, variants in self.ptm_entries().items():
            v = variants[0]
            if "value" not in v:
                continue
            name = v["name"].split(".")[-1]
            values[name] = eval(v["value"], {"__builtins__": {}}, values)  # "0", "0+1", or an earlier name
            self.assertEqual(getattr(self.binding, name), values[name], name)
            checked += 1
        self.assertGreaterEqual(checked, 19)


if __name__ == "__main__":
    if not GENERATOR or not os.path.exists(os.path.join(GENERATOR, "gen2.py")):
        print("OpenCV's Python generator (gen2.py, hdr_parser.py) not found%s: scripts/deps fetches Debian's; "
              "or set PTMKIT_OPENCV_PYTHON_GENERATOR to an OpenCV source's modules/python/src2"
              % (" in " + GENERATOR if GENERATOR else ""))
        sys.exit(77)
    unittest.main(argv=sys.argv[:1], verbosity=2)
