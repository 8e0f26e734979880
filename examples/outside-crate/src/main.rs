fn main() {
    for &(e, de) in &[(0.0, 0.0), (0.5, -0.25), (-0.8, 0.1), (1.0, 1.0)] {
        let (u, alpha) = outside_crate::control(e, de);
        println!("e = {e:5.2}  de = {de:5.2}  ->  u = {u:+.6}  alpha = {alpha:.6}");
    }
    for &service in &[0.0, 2.5, 5.0, 10.0] {
        println!("service = {service:4.1}  ->  tip = {:.6}", outside_crate::tip(service));
    }
}
