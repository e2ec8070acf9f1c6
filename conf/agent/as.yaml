# AS (section 6.4.2, eq. 6.14): TD3 whose policy plans n actions per movement; the critics still see
# every intermediate state (eqs. 6.15-6.18). Table 6.1 varies n in 1, 3, 5, 6; n = 1 is `td3`.
defaults:
  - td3
  - _self_
n: 5
