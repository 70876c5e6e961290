import contextlib
import io
import json
import tempfile
import unittest

from onlinesurg_bench import COMPONENTS, __main__ as cli
from tests import helpers


class MainTest(unittest.TestCase):
    def test_every_component_renders_its_fixture(self):
        for component in COMPONENTS:
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                self.assertEqual(cli.main([component, "--load", str(helpers.FIXTURES / f"{component}.json")]), 0)
            self.assertTrue(out.getvalue().startswith("### "), component)
            self.assertIn("|---", out.getvalue(), component)

    def test_save_writes_the_data_it_rendered(self):
        with tempfile.NamedTemporaryFile("r", suffix=".json") as saved:
            with contextlib.redirect_stdout(io.StringIO()):
                cli.main(["camera", "--load", str(helpers.FIXTURES / "camera.json"), "--save", saved.name])
            self.assertEqual(json.load(open(saved.name)), helpers.fixture("camera"))

    def test_unknown_component_is_refused(self):
        with contextlib.redirect_stderr(io.StringIO()), self.assertRaises(SystemExit):
            cli.main(["robot"])


if __name__ == "__main__":
    unittest.main()
