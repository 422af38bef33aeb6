"""save_figure's vector copy: SVG by default, none inside vector_copies(None)."""

from railslosh.io.figures import pyplot, save_figure, vector_copies


def _fig():
    fig, ax = pyplot().subplots(figsize=(2, 2), layout="constrained")
    ax.plot([0, 1], [1, 0])
    return fig


def test_vector_copy_follows_the_context(tmp_path):
    assert [p.name for p in save_figure(_fig(), tmp_path / "a.png")] == ["a.png", "a.svg"]
    with vector_copies(None):
        assert [p.name for p in save_figure(_fig(), tmp_path / "b.png")] == ["b.png"]
        assert save_figure(_fig(), tmp_path / "c.png", vector="svg")[1].name == "c.svg"
    assert (tmp_path / "a.svg").stat().st_size > 1000 and not (tmp_path / "b.svg").exists()
    assert [p.name for p in save_figure(_fig(), tmp_path / "d.png")] == ["d.png", "d.svg"]
