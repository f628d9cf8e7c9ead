"""bag check flags a topic whose stamps repeat or go back (a re-sent command), and nothing else."""

from spacecraft_sim.bag.check import check_bag
from spacecraft_sim.bag.writer import BagWriter


def _bag(path, stamps_a, stamps_b):
    with BagWriter(path) as w:
        w.add_topic("/a", "rosgraph_msgs/msg/Clock", [])
        w.add_topic("/b", "rosgraph_msgs/msg/Clock", [])
        for t in stamps_a:
            w.write("/a", b"\x00\x01\x00\x00" + t.to_bytes(8, "little"), t)
        for t in stamps_b:
            w.write("/b", b"\x00\x01\x00\x00" + t.to_bytes(8, "little"), t)


def test_a_repeated_stamp_is_noted_on_its_topic_only(tmp_path):
    _bag(tmp_path / "bag", [0, 100, 200, 300], [0, 100, 100, 200, 50, 300])
    report = check_bag(tmp_path / "bag")
    assert report.ok  # the bag is sound: a repeated stamp is a note, not damage
    assert report.notes == ["/b: 2 message(s) whose stamp repeats or goes back (e.g. re-sent for a stamp "
                            "already recorded)"]
    assert "note: /b: 2 message(s)" in str(report)


def test_increasing_stamps_give_no_note(tmp_path):
    _bag(tmp_path / "bag", [0, 100, 200], [0, 1, 2])
    assert check_bag(tmp_path / "bag").notes == []
