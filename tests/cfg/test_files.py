"""Atomic writes: a failed write (disk full, a library's wrapped error) leaves the old file and no temp file."""

import errno
import os

import pytest

from cfg.files import WriteFailed, atomic_path, write_text


def _listing(folder):
    return sorted(os.listdir(folder))


def test_success_replaces_the_file(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("old")
    write_text(str(target), "new")
    assert target.read_text() == "new" and _listing(tmp_path) == ["a.txt"]


@pytest.mark.parametrize("error, message", [
    (OSError(errno.ENOSPC, "No space left on device"), "the disk is full: free space or write elsewhere"),
    (OSError(errno.EROFS, "Read-only file system"), "the file system is read-only"),
    (RuntimeError("[enforce fail at inline_container.cc:664] . unexpected pos 2188224 vs 2188112"),
     "unexpected pos"),  # torch.save on a full disk
])
def test_failed_write_keeps_the_old_file_and_removes_the_temp_file(tmp_path, error, message):
    target = tmp_path / "model_3.pt"
    target.write_text("the checkpoint that worked")
    with pytest.raises(WriteFailed, match=message) as info:
        with atomic_path(str(target)) as tmp:
            with open(tmp, "w") as f:
                f.write("half a checkpo")  # a partial file, then the failure
            raise error
    assert str(info.value).startswith(f"cannot write {target}: ")
    assert target.read_text() == "the checkpoint that worked" and _listing(tmp_path) == ["model_3.pt"]


def test_other_errors_pass_through_and_leave_nothing(tmp_path):
    with pytest.raises(ValueError, match="export differs"):
        with atomic_path(str(tmp_path / "policy.onnx")) as tmp:
            open(tmp, "w").close()
            raise ValueError("export differs")
    assert _listing(tmp_path) == []


def test_two_writers_of_one_file_never_share_a_temp_file_and_permissions_are_the_usual(tmp_path):
    target = str(tmp_path / "tables.md")
    with atomic_path(target) as first, atomic_path(target) as second:
        assert first != second and os.path.dirname(first) == str(tmp_path)
        for tmp, text in ((first, "first"), (second, "second")):
            with open(tmp, "w") as f:
                f.write(text)
    assert open(target).read() == "first" and _listing(tmp_path) == ["tables.md"]  # the last rename wins
    mask = os.umask(0)
    os.umask(mask)
    assert os.stat(target).st_mode & 0o777 == 0o666 & ~mask
