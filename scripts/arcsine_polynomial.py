#!/usr/bin/python3
"""The polynomial of src/quality/batch_arccos.cpp, derived in exact rational arithmetic.

asin(s) = s + s z P(z) with z = s^2, and for s in [0, 1/2] (z in [0, 1/4])
P(z) = sum_{n>=1} C(2n, n) / (4^n (2n + 1)) z^(n-1). Its Taylor polynomial of degree 60
is economized (its top terms traded, one at a time, for shifted Chebyshev polynomials
T_k(8z - 1), which stay within +-1 on the interval) down to degree 12. The bound printed
first is what the trades and the dropped tail can add to P, absolute; the coefficients
follow, low degree first, as the shortest decimals that give their doubles.

    /usr/bin/python3 scripts/arcsine_polynomial.py [DEGREE]
"""
import sys
from fractions import Fraction
from math import comb

TAYLOR_DEGREE = 60
Z_MAX = Fraction(1, 4)


def taylor(count):
    """The coefficients of z^0 .. z^(count-1) of P."""
    return [Fraction(comb(2 * n, n), 4**n * (2 * n + 1)) for n in range(1, count + 1)]


def shifted_chebyshev(k):
    """T_k(8z - 1) as the coefficients of z^0 .. z^k."""
    prev, cur = [Fraction(1)], [Fraction(0), Fraction(1)]
    if k == 0:
        t = prev
    else:
        for _ in range(k - 1):
            nxt = [Fraction(0)] + [2 * c for c in cur]
            for i, c in enumerate(prev):
                nxt[i] -= c
            prev, cur = cur, nxt
        t = cur
    out = [Fraction(0)] * (k + 1)
    for j, c in enumerate(t):  # c (8z - 1)^j
        for i in range(j + 1):
            out[i] += c * comb(j, i) * 8**i * (-1) ** (j - i)
    return out


def economized(degree):
    coefs = taylor(TAYLOR_DEGREE + 2)
    # The tail past the Taylor degree: its terms fall at least 4-fold, so under 4/3 of its first.
    bound = coefs[TAYLOR_DEGREE + 1] * Z_MAX ** (TAYLOR_DEGREE + 1) / (1 - Z_MAX)
    p = coefs[: TAYLOR_DEGREE + 1]
    for k in range(TAYLOR_DEGREE, degree, -1):
        t = shifted_chebyshev(k)
        m = p[k] / t[k]
        for i in range(k + 1):
            p[i] -= m * t[i]
        bound += abs(m)
    return p[: degree + 1], bound


def main():
    degree = int(sys.argv[1]) if len(sys.argv) > 1 else 12
    p, bound = economized(degree)
    print(f"# degree {degree}: |P - polynomial| <= {float(bound):.3g} on [0, 1/4]")
    for c in p:
        print(repr(float(c)))


if __name__ == "__main__":
    main()
