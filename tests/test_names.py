"""One import root (issue 21): everything installs under granukin, and nothing of ours is
reached under a bare name (langevin, boxes, meanfield, scenes, paper_checks). In the
repository the folders themselves sit on the path of a test run, so a string naming a bare
package (an importlib or importlib.resources call) would pass here and fail on a user's
machine; this test runs in a fresh interpreter outside the repository."""
import subprocess
import sys
import textwrap

BARE = ("langevin", "boxes", "meanfield", "scenes", "paper_checks")


def test_no_module_is_reached_under_a_bare_name(tmp_path):
    script = textwrap.dedent(f"""
        import importlib, pkgutil, sys
        import granukin
        for name in {BARE!r}:
            package = importlib.import_module("granukin." + name)
            for module in pkgutil.walk_packages(package.__path__, "granukin." + name + "."):
                if not module.name.endswith("__main__"):
                    importlib.import_module(module.name)
        from granukin import scenes
        from granukin.scenes.cli import default_scene
        from granukin.paper_checks import names, run
        assert "model" in default_scene()
        scenes.run({{"model": "boxes", "params": {{"N": 30, "M": 10}}, "observe": {{"P0": True}}}})
        assert names() and run("sec4_unbiased", "quick", {str(tmp_path)!r}).verdict == "passed"
        bare = sorted(m for m in sys.modules if m.split(".")[0] in {BARE!r})
        print("bare:", bare)
        assert not bare, bare
    """)
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
