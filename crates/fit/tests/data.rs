//! Reading measured profiles.

use granhydro_fit::data::ProfileData;

#[test]
fn anisotropic_temperatures_combine_and_density_integrates() {
    let text = "# comment\nz [d],n,T_z,T_x,n_err,T_z_err,T_x_err,extra\n\
                0,1.0,3.0,1.5,0.1,0.3,0.15,x\n1,3.0,6.0,3.0,0.2,0.6,0.3,y\n2,1.0,3.0,1.5,0.1,0.3,0.15,z\n";
    let d = ProfileData::parse(text, "mem.csv").unwrap();
    assert_eq!(d.z, [0.0, 1.0, 2.0]);
    // T = T_z/3 + 2 T_x/3
    assert_eq!(d.t, [2.0, 4.0, 2.0]);
    let te = d.t_err.as_ref().unwrap()[0];
    assert!((te - (0.09f64 / 9.0 + 4.0 * 0.0225 / 9.0).sqrt()).abs() < 1e-15);
    assert!((d.integral_n() - 4.0).abs() < 1e-15);
}

#[test]
fn malformed_rows_are_located() {
    let e = ProfileData::parse("z,n,T\n1,2\n", "f.csv").unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (2, Some("T")));
    let e = ProfileData::parse("z,n,T,n_err\n1,2,3,1\n2,2,3,-1\n", "f.csv").unwrap_err();
    assert!(e.to_string().contains("error bar must be > 0"), "{e}");
    let e = ProfileData::parse("z,n,T\n1,inf,3\n", "f.csv").unwrap_err();
    assert!(e.to_string().contains("f.csv, line 2, column `n`"), "{e}");
    let e = ProfileData::parse("", "f.csv").unwrap_err();
    assert!(e.to_string().contains("empty file"), "{e}");
}

#[test]
fn columns_in_memory_follow_the_rules_of_a_file() {
    let col = |name: &str, v: &[f64]| (name.to_owned(), v.to_vec());
    let text = "z,n,T_z,T_x,n_err,T_z_err,T_x_err\n0,1.0,3.0,1.5,0.1,0.3,0.15\n1,3.0,6.0,3.0,0.2,0.6,0.3\n";
    let from_file = ProfileData::parse(text, "mem.csv").unwrap();
    let from_columns = ProfileData::from_columns(
        "arrays",
        vec![
            col("z", &[0.0, 1.0]),
            col("n", &[1.0, 3.0]),
            col("T_z", &[3.0, 6.0]),
            col("T_x", &[1.5, 3.0]),
            col("n_err", &[0.1, 0.2]),
            col("T_z_err", &[0.3, 0.6]),
            col("T_x_err", &[0.15, 0.3]),
        ],
    )
    .unwrap();
    assert_eq!(from_columns, from_file);
    let err = |columns| {
        ProfileData::from_columns("arrays", columns)
            .unwrap_err()
            .to_string()
    };
    let e = err(vec![
        col("z", &[0.0, 1.0]),
        col("n", &[1.0]),
        col("T", &[1.0, 1.0]),
    ]);
    assert!(e.contains("column `n`") && e.contains("same length"), "{e}");
    let e = err(vec![
        col("z", &[0.0]),
        col("n", &[1.0]),
        col("T", &[1.0]),
        col("Tz", &[1.0]),
    ]);
    assert!(e.contains("unknown column") && e.contains("T_z"), "{e}");
    let e = err(vec![
        col("z", &[0.0, 1.0]),
        col("n", &[1.0, 2.0]),
        col("T", &[1.0, 1.0]),
        col("n_err", &[0.1, -0.1]),
    ]);
    assert!(
        e.contains("element 1") && e.contains("error bar must be > 0"),
        "{e}"
    );
    let e = err(vec![
        col("z", &[0.0]),
        col("n", &[f64::NAN]),
        col("T", &[1.0]),
    ]);
    assert!(e.contains("not finite"), "{e}");
    let e = err(vec![col("z", &[0.0]), col("n", &[1.0])]);
    assert!(e.contains("give `T`, or both `T_z` and `T_x`"), "{e}");
}

/// Issue 13, item 8: each bad data file is refused with its file, line and column.
#[test]
fn bad_values_and_layouts_are_refused_with_line_and_column() {
    let cases: [(&str, usize, Option<&str>, &str); 11] = [
        (
            "z,n,T\n1,0.3,2\n2,-0.3,2\n",
            3,
            Some("n"),
            "a density must be > 0",
        ),
        (
            "z,n,T\n1,0,2\n2,0.3,2\n",
            2,
            Some("n"),
            "a density must be > 0",
        ),
        (
            "z,n,T\n1,0.3,2\n2,0.3,0\n",
            3,
            Some("T"),
            "a temperature must be > 0",
        ),
        (
            "z,n,T_z,T_x\n1,0.3,2,-1\n2,0.3,2,1\n",
            2,
            Some("T_x"),
            "a temperature must be > 0",
        ),
        // A decimal comma shifts the columns: one cell too many.
        (
            "z,n,T\n1,0.3,2\n2,0,3,2\n",
            3,
            None,
            "row has 4 cells, the header 3",
        ),
        (
            "z,n,T,n\n1,0.3,2,0.3\n2,0.3,2,0.3\n",
            1,
            Some("n"),
            "repeated column name",
        ),
        (
            "z,n,T\n1,0.3,2\n1,0.3,2\n",
            3,
            Some("z"),
            "heights must increase strictly",
        ),
        (
            "z,n,T\n2,0.3,2\n1,0.3,2\n",
            3,
            Some("z"),
            "heights must increase strictly",
        ),
        ("z,n,T\n1,0.3,2\n", 2, Some("z"), "at least 2 heights"),
        // issue 31, item 13: extreme values are written short, not as 309-digit decimals
        (
            "z,n,T\n1e308,0.3,2\n1.34,0.3,2\n",
            3,
            Some("z"),
            "1.34 after 1e308: heights must increase strictly",
        ),
        (
            "z,n,T\n1,-1e300,2\n2,0.3,2\n",
            2,
            Some("n"),
            "-1e300: a density must be > 0",
        ),
    ];
    for (text, line, column, message) in cases {
        let e = ProfileData::parse(text, "f.csv").unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (line, column), "{text}: {e}");
        assert!(e.to_string().contains(message), "{text}: {e}");
        assert!(e.to_string().starts_with("f.csv, line"), "{e}");
    }
}

/// Issue 13, item 8: a UTF-8 byte-order mark before the header is ignored.
#[test]
fn a_byte_order_mark_is_stripped() {
    let d = ProfileData::parse("\u{feff}z,n,T\n1,0.3,2\n2,0.2,1.5\n", "f.csv").unwrap();
    assert_eq!(d.z, [1.0, 2.0]);
    assert_eq!(d.n, [0.3, 0.2]);
}
