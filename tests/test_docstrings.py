"""The docstring examples of model/ and gear_fmu/ run, as the README's code blocks do: a changed API
fails here, not in a reader's hands."""

import doctest
import importlib
import pkgutil

import gear_fmu
import model


def _modules():
    for package in (model, gear_fmu):
        yield package
        for info in pkgutil.walk_packages(package.__path__, package.__name__ + "."):
            if info.name.startswith("gear_fmu.companions."):
                continue  # FMU payloads: they import the exit guard under its in-FMU name
            if info.name.endswith(".__main__"):
                continue  # python -m's entry: importing it runs the command
            yield importlib.import_module(info.name)


def test_the_docstring_examples_run():
    finder, runner = doctest.DocTestFinder(), doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    examples = 0
    for module in _modules():
        for test in finder.find(module):
            examples += len(test.examples)
            runner.run(test)
    failed, attempted = runner.summarize(verbose=False)
    assert failed == 0 and attempted == examples
    assert examples >= 4  # resonance_range, hunting_cycles, single_pitch_tolerance at least
