"""The one figure renderer (studies/_figures.py)."""

from IPython.core.interactiveshell import InteractiveShell
from IPython.utils.capture import capture_output

from nmpc_teach.studies import _figures


def test_new_figure_renders_png_without_pyplot(tmp_path):
    fig, axes = _figures.new_figure((4, 3), nrows=2, ncols=1)
    axes[0].plot([0, 1], [0, 1])
    data = _figures.png(fig, dpi=50)
    assert data[:4] == b"\x89PNG"
    path = _figures.save(fig, tmp_path / "sub" / "f.png", dpi=50)
    assert path.read_bytes()[:4] == b"\x89PNG"


def test_show_displays_an_image_not_the_text_repr():
    InteractiveShell.instance()
    fig = _figures.new_figure((3, 2))
    fig.add_subplot().plot([1, 2])
    with capture_output() as cap:
        _figures.show(fig)
    (out,) = cap.outputs
    assert out.data["image/png"].startswith("iVBORw0KGgo")      # base64 of the PNG signature
