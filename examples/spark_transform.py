"""Transform the points of a Parquet dataset with one pose in Spark, and write a Parquet dataset.

    spark-submit examples/spark_transform.py IN_DIR OUT_DIR "tx,ty,tz,qw,qx,qy,qz"
    python examples/spark_transform.py IN_DIR OUT_DIR "1,2,3,1,0,0,0"      # local[*]

Every worker needs the `rigid` package (the wheel installed on the workers, or an archived
venv shipped with `--archives`; see the README, "Scale-out"). The columns follow CONVENTIONS.md
("Arrow columns"): points x, y, z; every other column is passed through unchanged.
"""

import sys

from pyspark.sql import SparkSession

import rigid.spark


def main(src: str, dst: str, pose: str) -> None:
    spark = SparkSession.builder.appName("rigid-transform").getOrCreate()
    df = spark.read.parquet(src)
    # One rigid call per Arrow batch, one thread per task (Spark runs one task per core).
    out = rigid.spark.transform(df, pose=pose)
    out.write.mode("overwrite").parquet(dst)
    spark.stop()


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(*sys.argv[1:])
