"""The compiled CSV text: every double reads back to itself, bit for bit."""

import numpy as np

from pfaffian.sim.csv_text import LARGEST, SMALLEST, CsvText, csv_rows


def _read(text):
    return np.array([[float(x) for x in line.split(",")] for line in text.splitlines()])


def _same_bits(a, b):
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


def test_random_doubles_of_every_magnitude_read_back_exactly():
    rng = np.random.default_rng(7)
    bits = rng.integers(0, 2**63, 200_000, dtype=np.int64).view(np.float64)
    bits = bits[np.isfinite(bits) & (np.abs(bits) >= SMALLEST) & (np.abs(bits) <= LARGEST)]
    signs = rng.choice([-1.0, 1.0], bits.size)
    usual = rng.standard_normal(100_000) * 10.0 ** rng.integers(-12, 12, 100_000)
    for values in (bits * signs, usual):
        table = values[: values.size // 7 * 7].reshape(-1, 7)
        assert _same_bits(_read(bytes(csv_rows(table)).decode()), table)


def test_powers_of_ten_their_neighbours_and_special_values():
    powers = 10.0 ** np.arange(-280, 281)
    near = np.concatenate([powers, np.nextafter(powers, 0), np.nextafter(powers, np.inf)])
    integers = np.array([0.1, 1 / 3, 2.0**53, 2.0**53 + 2, 123456789012345678.0, 9.5, 100.0])
    for values in (near, integers):
        table = values.reshape(1, -1)
        assert _same_bits(_read(bytes(csv_rows(table)).decode()), table)
    special = np.array([[np.nan, np.inf, -np.inf, 0.0, -0.0, 1.0, -2.5, 1e100]])
    text = bytes(csv_rows(special)).decode()
    assert text == "nan,inf,-inf,0,-0,1e+00,-2.5e+00,1e+100\n"
    back = _read(text)
    assert np.isnan(back[0, 0]) and _same_bits(back[:, 1:], special[:, 1:])


def test_magnitudes_beyond_the_compiled_range_use_the_shortest_repr():
    table = np.array([[1.0, 5e-324], [1e300, -1.7976931348623157e308]])
    text = bytes(CsvText().rows(table)).decode()
    assert _same_bits(_read(text), table)
    assert text.splitlines()[1] == "1e+300,-1.7976931348623157e+308"


def test_numbers_equal_the_savetxt_text_that_was_written_before(tmp_path):
    rng = np.random.default_rng(3)
    table = rng.standard_normal((500, 9)) * 10.0 ** rng.integers(-6, 6, (500, 9))
    np.savetxt(tmp_path / "before.csv", table, delimiter=",")  # the %.18e of earlier files
    formatter = CsvText()
    (tmp_path / "after.csv").write_bytes(bytes(formatter.rows(table[:200])))
    with (tmp_path / "after.csv").open("ab") as file:
        file.write(formatter.rows(table[200:]))  # the buffer is reused between chunks
    before = np.loadtxt(tmp_path / "before.csv", delimiter=",")
    assert _same_bits(np.loadtxt(tmp_path / "after.csv", delimiter=","), before)
