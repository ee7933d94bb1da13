<robot name="r"><link name="יייייייייכיייייייייייייייייי&י."/></robot>
