# Tests of the Python module `collarmesh` (python/collarmesh_module.cpp), run by /usr/bin/python3
# with the module's build folder on PYTHONPATH: the arrays it answers, second order, the report,
# progress, cancellation from the callback and from another thread while the GIL is released,
# BREP strings, files written on request, and the errors of bad calls and bad input.
import os
import tempfile
import threading
import time
import unittest

import numpy as np

import collarmesh

DATA = os.environ["COLLARMESH_TEST_DATA"]
BAR = os.path.join(DATA, "bar.poly")  # [0,10] x [0,1] x [0,1], markers 1, 2, 3
BORE = os.path.join(DATA, "box-with-bore.brep")  # 10 x 20 x 30 less a bore of radius 4


def volumes(points, tets):
    a, b, c, d = (points[tets[:, i]] for i in range(4))
    return np.einsum("ij,ij->i", np.cross(b - a, c - a), d - a) / 6


class MeshFile(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.r = collarmesh.mesh(BAR, verify=True)

    def test_arrays(self):
        r = self.r
        p, t = r["points"], r["tetrahedra"]
        self.assertEqual(p.shape[1], 3)
        self.assertEqual(t.shape[1], 4)
        self.assertEqual(r["order"], 1)
        self.assertEqual(len(r["regions"]), len(t))
        self.assertEqual(r["triangles"].shape[1], 3)
        self.assertEqual(len(r["triangle_markers"]), len(r["triangles"]))
        self.assertTrue(t.min() >= 0 and t.max() < len(p))
        self.assertEqual(set(r["triangle_markers"].tolist()), {1, 2, 3})

    def test_volume_is_the_bar(self):
        v = volumes(self.r["points"], self.r["tetrahedra"])
        self.assertTrue((np.abs(v) > 0).all())
        self.assertAlmostEqual(float(np.abs(v).sum()), 10.0, delta=1e-9 * 10)

    def test_report(self):
        rep = self.r["report"]
        self.assertEqual(rep["counts"]["tetrahedra"], len(self.r["tetrahedra"]))
        self.assertEqual(rep["counts"]["vertices"], len(self.r["points"]))
        self.assertTrue(rep["verify"]["holds"])
        self.assertEqual(rep["quality"]["above_mu"], 0)  # every angle is 90 degrees
        self.assertEqual(rep["angles"]["theta_star_deg"], 60.0)

    def test_boundary_triangles_cover_the_surface(self):
        p, tri = self.r["points"], self.r["triangles"]
        area = np.linalg.norm(np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]),
                              axis=1).sum() / 2
        self.assertAlmostEqual(float(area), 42.0, delta=1e-9 * 42)


class SecondOrder(unittest.TestCase):
    def test_ten_nodes_at_the_edges_midpoints(self):
        lin = collarmesh.mesh(BAR)
        r = collarmesh.mesh(BAR, order=2)
        p, t = r["points"], r["tetrahedra"]
        self.assertEqual(t.shape, (len(lin["tetrahedra"]), 10))
        self.assertEqual(r["triangles"].shape[1], 6)
        np.testing.assert_array_equal(t[:, :4], lin["tetrahedra"])
        edges = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]  # VTK and Abaqus order
        for k, (i, j) in enumerate(edges):
            np.testing.assert_allclose(p[t[:, 4 + k]], (p[t[:, i]] + p[t[:, j]]) / 2, atol=1e-12)
        # One midside node per edge, shared by the tetrahedra around it.
        n_edges = len({tuple(sorted(e)) for row in lin["tetrahedra"] for e in
                       [(row[i], row[j]) for i, j in edges]})
        self.assertEqual(len(p), len(lin["points"]) + n_edges)


class Progress(unittest.TestCase):
    def test_stages_in_order(self):
        stages = []
        collarmesh.mesh(BAR, progress=lambda info: stages.append(info["stage"]))
        firsts = [s for i, s in enumerate(stages) if s not in stages[:i]]
        self.assertEqual(firsts[:3], ["read", "collar", "refine"])
        self.assertIn("quality", firsts)

    def test_false_cancels(self):
        with self.assertRaises(collarmesh.Cancelled):
            collarmesh.mesh(BAR, progress=lambda info: info["stage"] != "refine")

    def test_exception_in_callback_is_raised(self):
        def fail(info):
            raise KeyError("from the callback")

        with self.assertRaises(KeyError):
            collarmesh.mesh(BAR, progress=fail)


class Threads(unittest.TestCase):
    def test_cancel_from_another_thread_while_meshing(self):
        # The GIL is released while meshing: this thread counts, then cancels.
        token = collarmesh.CancelToken()
        ticks = []
        refining = threading.Event()

        def watcher():
            refining.wait(120)
            for _ in range(5):
                ticks.append(time.monotonic())
                time.sleep(0.05)
            token.cancel()

        def progress(info):
            if info["stage"].startswith("refine"):
                refining.set()

        w = threading.Thread(target=watcher)
        w.start()
        start = time.monotonic()
        with self.assertRaises(collarmesh.Cancelled):
            collarmesh.mesh(BORE, progress=progress, cancel=token)
        w.join()
        self.assertTrue(token.cancelled)
        self.assertEqual(len(ticks), 5)
        # Cancelled within a second or so of the request, well before the 15 s run ends.
        self.assertLess(time.monotonic() - ticks[-1], 2.0, "cancel took too long")
        self.assertLess(time.monotonic() - start, 60.0)


def quadratic_volume(points, tets):
    """Volume of 10-node tetrahedra (VTK order) by the 4-point Gauss rule of C3D10."""
    dl = np.array([[-1, -1, -1], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    edges = [(0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3)]
    g1, g2 = 0.5854101966249685, 0.1381966011250105
    total = 0.0
    for q in range(4):
        lam = np.full(4, g2)
        lam[q] = g1
        grads = [(4 * lam[i] - 1) * dl[i] for i in range(4)]
        grads += [4 * (lam[i] * dl[j] + lam[j] * dl[i]) for i, j in edges]
        jac = np.einsum("mna,nb->mab", points[tets], np.array(grads))
        total += np.linalg.det(jac).sum() / 24
    return total


class Bore(unittest.TestCase):
    """The box with a bore, from a BREP string at order 1 and from its file at order 2."""

    @classmethod
    def setUpClass(cls):
        with open(BORE) as f:
            cls.lin = collarmesh.mesh_brep(f.read())
        cls.quad = collarmesh.mesh(BORE, order=2)
        cls.exact = 10 * 20 * 30 - np.pi * 4 ** 2 * 30

    def test_brep_string_gives_the_part_and_its_face_names(self):
        r = self.lin
        v = volumes(r["points"], r["tetrahedra"]).sum()
        # The bore is meshed on its tessellation, chords inside the circle: the mesh is a little
        # larger, by at most the bore's area times its sagitta (deflection 0.002 of the
        # diagonal).
        sagitta = 0.002 * np.sqrt(10 ** 2 + 20 ** 2 + 30 ** 2)
        self.assertGreater(v, self.exact)
        self.assertLess(v - self.exact, 2 * np.pi * 4 * 30 * sagitta)
        names = r["marker_names"]
        self.assertEqual(sorted(names.values()), ["Face%d" % i for i in range(1, 8)])
        self.assertEqual(set(r["triangle_markers"].tolist()), set(names))

    def test_midside_nodes_of_the_bore_on_the_cylinder(self):
        r = self.quad
        p, t, tri = r["points"], r["tetrahedra"], r["triangles"]
        np.testing.assert_array_equal(t[:, :4], self.lin["tetrahedra"])
        self.assertGreater(r["midside_on_surface"], 0)
        # The boundary triangles of the bore (corners on its tessellation, radius at most 4 about
        # (5, 10)): each midside node is on the cylinder, or at its edge's midpoint where an
        # element would fold or the chord is short beside its distance to the surface.
        radius = lambda x: np.hypot(x[..., 0] - 5, x[..., 1] - 10)
        bore = tri[(radius(p[tri[:, :3]]) < 4 + 1e-9).all(axis=1)]
        self.assertGreater(len(bore), 1000)
        edges = [(0, 1), (1, 2), (2, 0)]
        mids = np.concatenate([bore[:, 3 + k] for k in range(3)])
        chord = np.concatenate([(p[bore[:, i]] + p[bore[:, j]]) / 2 for i, j in edges])
        on_cylinder = np.abs(radius(p[mids]) - 4) < 1e-9
        at_midpoint = (p[mids] == chord).all(axis=1)
        self.assertTrue((on_cylinder | at_midpoint).all())
        self.assertGreater(on_cylinder.mean(), 0.9)
        # The volume comes closer to the part's: by a factor of 10 here.
        v4 = volumes(self.lin["points"], self.lin["tetrahedra"]).sum()
        v10 = quadratic_volume(p, t)
        print("\n  bore: %d of %d midside nodes on the cylinder; volume error %.3g (4 nodes), "
              "%.3g (10 nodes)" % (on_cylinder.sum(), len(mids), (v4 - self.exact) / self.exact,
                                   (v10 - self.exact) / self.exact))
        self.assertLess(abs(v10 - self.exact), abs(v4 - self.exact) / 5)


class Output(unittest.TestCase):
    def test_writes_the_file_asked_for(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bar.inp")
            r = collarmesh.mesh(BAR, order=2, output=path)
            with open(path) as f:
                text = f.read()
            self.assertIn("C3D10", text)
            self.assertEqual(text.count("\n*ELEMENT"), 1)
            self.assertEqual(r["tetrahedra"].shape[1], 10)


class Errors(unittest.TestCase):
    def test_missing_file(self):
        with self.assertRaisesRegex(collarmesh.InputError, "no such file"):
            collarmesh.mesh(os.path.join(DATA, "no-such-file.off"))

    def test_malformed_file(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "bad.off")
            with open(path, "w") as f:
                f.write("OFF\n3 1 0\n0 0 0\n1 0 0\n")
            with self.assertRaisesRegex(collarmesh.InputError, "bad.off"):
                collarmesh.mesh(path)

    def test_open_surface_is_no_plc(self):
        with self.assertRaisesRegex(collarmesh.InputError, "not a valid PLC"):
            collarmesh.mesh(os.path.join(DATA, "open-box.off"))

    def test_bad_brep_string_is_named_so(self):
        with self.assertRaisesRegex(collarmesh.InputError, "^BREP string: ") as caught:
            collarmesh.mesh_brep("not a shape")
        self.assertNotIn("shape.brep", str(caught.exception))

    def test_unknown_option(self):
        with self.assertRaisesRegex(TypeError, "unknown option 'mux'"):
            collarmesh.mesh(BAR, mux=2)

    def test_bad_order_and_type(self):
        with self.assertRaises(ValueError):
            collarmesh.mesh(BAR, order=3)
        with self.assertRaises(ValueError):
            collarmesh.mesh(BAR, output="bar.xyz")

    def test_vertex_guard(self):
        with self.assertRaises(collarmesh.LimitReached):
            collarmesh.mesh(BAR, max_points=200)

    def test_defaults_are_options(self):
        d = collarmesh.defaults()
        self.assertEqual(d["mu"], 2.0)
        self.assertEqual(d["order"], 1)
        collarmesh.mesh(BAR, **{k: v for k, v in d.items() if k != "max_edge"})

    def test_errors_are_collarmesh_errors(self):
        for e in (collarmesh.InputError, collarmesh.LimitReached, collarmesh.Cancelled):
            self.assertTrue(issubclass(e, collarmesh.Error))
        self.assertTrue(issubclass(collarmesh.Error, RuntimeError))


if __name__ == "__main__":
    unittest.main(verbosity=2)
