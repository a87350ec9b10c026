"""Optional heavy packages are imported when asked for, quietly."""

import subprocess
import sys


def test_import_do_mpc_returns_do_mpc_without_its_notes_and_nmpc_teach_does_not_load_it():
    code = ("import sys, warnings\n"
            "import nmpc_teach\n"
            "from nmpc_teach._optional import import_do_mpc\n"
            "print('do_mpc' in sys.modules)\n"
            "with warnings.catch_warnings(record=True) as seen:\n"
            "    warnings.simplefilter('always')\n"
            "    mod = import_do_mpc()\n"
            "print(mod.__name__, 'do_mpc' in sys.modules, [str(w.message)[:40] for w in seen])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split("\n")[:2] == ["False", "do_mpc True []"], out
